//! What a mesh is given where its source has none: smooth area-weighted normals, and the
//! per-vertex tangent frames the normal maps need.

use super::v3;
use glam::{Vec2, Vec3};

/// Smooth vertex normals: the sum of the (area-weighted) face normals around each vertex.
/// Vertices of degenerate faces only get +Y.
pub fn smooth_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for f in indices.chunks_exact(3) {
        let [a, b, c] = [f[0], f[1], f[2]].map(|i| v3(positions[i as usize]));
        let n = (b - a).cross(c - a); // length = 2 * area: area weighting for free
        if n.is_finite() {
            for &i in f {
                acc[i as usize] += n;
            }
        }
    }
    acc.into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y).to_array())
        .collect()
}

/// Per-vertex tangent frames (Lengyel's method): per-face dP/du and dP/dv accumulated at the
/// vertices, then Gram-Schmidt against the normal; the sign records whether (T, B, N) is
/// right-handed, so mirrored UV islands get the right bitangent. Faces with zero UV area add
/// nothing; a vertex left with no usable tangent gets any unit vector orthogonal to its normal.
pub fn tangent_frames(
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    uvs: &[[f32; 2]],
    indices: &[u32],
) -> Vec<[f32; 4]> {
    let mut tan = vec![Vec3::ZERO; positions.len()];
    let mut bit = vec![Vec3::ZERO; positions.len()];
    for f in indices.chunks_exact(3) {
        let [i0, i1, i2] = [f[0], f[1], f[2]].map(|i| i as usize);
        let (p0, p1, p2) = (v3(positions[i0]), v3(positions[i1]), v3(positions[i2]));
        let (t0, t1, t2) = (
            Vec2::from_array(uvs[i0]),
            Vec2::from_array(uvs[i1]),
            Vec2::from_array(uvs[i2]),
        );
        let (e1, e2) = (p1 - p0, p2 - p0);
        let (d1, d2) = (t1 - t0, t2 - t0);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.abs() < 1e-12 || !det.is_finite() {
            continue; // zero UV area: no information about the tangent
        }
        // Weighting by the face's geometric area keeps big faces dominant whatever their UV scale.
        let area = e1.cross(e2).length();
        let t = (e1 * d2.y - e2 * d1.y).normalize_or_zero() * area;
        let b = (e2 * d1.x - e1 * d2.x).normalize_or_zero() * area;
        let b = if det < 0.0 { -b } else { b };
        let t = if det < 0.0 { -t } else { t };
        if !t.is_finite() || !b.is_finite() {
            continue;
        }
        for i in [i0, i1, i2] {
            tan[i] += t;
            bit[i] += b;
        }
    }
    (0..positions.len())
        .map(|i| {
            let n = v3(normals[i]);
            let t = tan[i] - n * n.dot(tan[i]);
            let t = t
                .try_normalize()
                .unwrap_or_else(|| n.any_orthonormal_vector());
            let w = if n.cross(t).dot(bit[i]) < 0.0 {
                -1.0
            } else {
                1.0
            };
            [t.x, t.y, t.z, w]
        })
        .collect()
}

/// Whether most of the faces (by area) wind clockwise seen from the side their vertex normals
/// point to.
pub(super) fn wound_against(positions: &[[f32; 3]], normals: &[[f32; 3]], indices: &[u32]) -> bool {
    let (mut with, mut against) = (0.0f64, 0.0f64);
    for f in indices.chunks_exact(3) {
        let [a, b, c] = [f[0], f[1], f[2]].map(|i| v3(positions[i as usize]));
        let face = (b - a).cross(c - a);
        let n = [f[0], f[1], f[2]]
            .iter()
            .map(|&i| v3(normals[i as usize]))
            .fold(Vec3::ZERO, |s, n| s + n);
        let d = face.dot(n);
        if d.is_finite() {
            let area = face.length() as f64;
            if d > 0.0 {
                with += area;
            } else if d < 0.0 {
                against += area;
            }
        }
    }
    against > with
}
