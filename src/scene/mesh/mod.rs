//! Triangle meshes on the CPU: OBJ loading through tobj, smooth normals where the file has none,
//! per-vertex tangent frames, and a few generated shapes (used by the default scene and by tests).

use crate::error::{Error, Result};
use glam::Vec3;
use std::path::PathBuf;

/// The largest OBJ file accepted, in bytes. Beyond this tobj's in-memory model would need
/// several times as much memory again; split or decimate the mesh.
pub const MAX_OBJ_BYTES: usize = 1 << 30;

/// An indexed triangle mesh with one index per vertex (position, normal, uv and tangent share it).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshData {
    /// Where it came from (a file path, or a name for a generated mesh), for error messages.
    pub name: PathBuf,
    /// Object-space positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit normals.
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates, OBJ convention: v grows upwards in the image.
    pub uvs: Vec<[f32; 2]>,
    /// Unit tangents (direction of growing u), orthogonal to the normal; `w` is the handedness:
    /// bitangent = `w * cross(normal, tangent)`.
    pub tangents: Vec<[f32; 4]>,
    /// Three per triangle, counter-clockwise seen from the front.
    pub indices: Vec<u32>,
    /// Whether the source had texture coordinates (otherwise all are zero and texture maps
    /// cannot be applied).
    pub has_uvs: bool,
    /// Linear RGBA vertex colours (glTF's COLOR_0), multiplying the albedo; empty for none.
    pub colors: Vec<[f32; 4]>,
}

/// An array as a vector.
fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

mod frames;
mod obj;
mod shapes;

use frames::wound_against;
pub use frames::{smooth_normals, tangent_frames};

impl MeshData {
    /// Builds a mesh from triangles, computing what is missing: smooth area-weighted normals when
    /// `normals` is `None` (or holds a zero or non-finite normal), and always the tangent frames.
    pub fn from_triangles(
        name: impl Into<PathBuf>,
        positions: Vec<[f32; 3]>,
        normals: Option<Vec<[f32; 3]>>,
        uvs: Option<Vec<[f32; 2]>>,
        indices: Vec<u32>,
    ) -> Result<Self> {
        let name = name.into();
        let n = positions.len();
        if indices.is_empty() || indices.len() % 3 != 0 {
            return Err(Error::mesh(
                &name,
                "has no triangles (only points or lines?); pbr-gl renders surfaces: give it faces (`f` lines)",
            ));
        }
        if let Some(&bad) = indices.iter().find(|&&i| i as usize >= n) {
            return Err(Error::mesh(
                &name,
                format!(
                    "a face refers to vertex {} but there are only {n}; fix the face indices",
                    bad as u64 + 1
                ),
            ));
        }
        if let Some(p) = positions.iter().find(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(Error::mesh(
                &name,
                format!("a vertex position is not a finite number ({p:?}); fix the `v` lines"),
            ));
        }
        let has_uvs = uvs.is_some();
        let uvs = match uvs {
            Some(u) if u.len() == n => u,
            Some(_) => {
                return Err(Error::mesh(
                    &name,
                    "has texture coordinates for some vertices only",
                ))
            }
            None => vec![[0.0, 0.0]; n],
        };
        if uvs.iter().any(|t| !t.iter().all(|c| c.is_finite())) {
            return Err(Error::mesh(
                &name,
                "a texture coordinate is not a finite number; fix the `vt` lines",
            ));
        }
        let mut indices = indices;
        if let Some(given) = normals.as_ref().filter(|g| g.len() == n) {
            if wound_against(&positions, given, &indices) {
                // Most faces wind clockwise seen from the side their own normals face: the file
                // was exported with the other winding. The normals say where outside is, so the
                // faces are turned to match (the shadow pass culls by winding).
                log::warn!(
                    "{}: most faces are wound clockwise against their normals; turning them",
                    name.display()
                );
                for f in indices.chunks_exact_mut(3) {
                    f.swap(1, 2);
                }
            }
        }
        let computed = smooth_normals(&positions, &indices);
        let normals = match normals {
            Some(given) if given.len() == n => given
                .iter()
                .zip(&computed)
                .map(|(g, c)| {
                    let g = v3(*g);
                    if g.is_finite() && g.length_squared() > 1e-12 {
                        g.normalize().to_array()
                    } else {
                        *c
                    }
                })
                .collect(),
            _ => computed,
        };
        let tangents = tangent_frames(&positions, &normals, &uvs, &indices);
        Ok(MeshData {
            name,
            positions,
            normals,
            uvs,
            tangents,
            indices,
            has_uvs,
            colors: Vec::new(),
        })
    }

    /// Axis-aligned bounds (min, max) of the positions.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(v3(*p)), hi.max(v3(*p))),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_frames(m: &MeshData) {
        for i in 0..m.positions.len() {
            let n = v3(m.normals[i]);
            let t = Vec3::new(m.tangents[i][0], m.tangents[i][1], m.tangents[i][2]);
            assert!((n.length() - 1.0).abs() < 1e-4, "normal {i} not unit");
            assert!((t.length() - 1.0).abs() < 1e-4, "tangent {i} not unit");
            assert!(n.dot(t).abs() < 1e-4, "tangent {i} not orthogonal");
            assert!(m.tangents[i][3].abs() == 1.0);
        }
    }

    #[test]
    fn faces_wound_against_their_normals_are_turned() {
        // A quad facing +Y by its normals, wound clockwise seen from +Y.
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            [0.0, 0.0, 1.0],
        ];
        let n = vec![[0.0, 1.0, 0.0]; 4];
        let cw = vec![0, 1, 2, 0, 2, 3];
        let m = MeshData::from_triangles("cw", p.clone(), Some(n.clone()), None, cw).unwrap();
        for f in m.indices.chunks_exact(3) {
            let [a, b, c] = [f[0], f[1], f[2]].map(|i| v3(m.positions[i as usize]));
            assert!((b - a).cross(c - a).y > 0.0, "{:?}", m.indices);
        }
        let ccw = vec![0, 2, 1, 0, 3, 2];
        let m = MeshData::from_triangles("ccw", p, Some(n), None, ccw.clone()).unwrap();
        assert_eq!(m.indices, ccw);
    }

    #[test]
    fn binary_files_and_non_convex_faces_are_refused_by_name() {
        let e = MeshData::from_obj_bytes("x.obj", b"\x89PNG\r\n\x1a\n...").unwrap_err();
        assert!(e.to_string().contains("a PNG image"), "{e}");
        let e = MeshData::from_obj_bytes("x.obj", b"v 0 0 0\x00\x01").unwrap_err();
        assert!(e.to_string().contains("binary data"), "{e}");
        // A star (concave) face on line 11, a convex square on line 12.
        let mut star = String::new();
        for i in 0..10 {
            let a = i as f32 * std::f32::consts::PI / 5.0;
            let r = if i % 2 == 0 { 1.0 } else { 0.4 };
            star += &format!("v {} {} 0\n", r * a.cos(), r * a.sin());
        }
        let square = "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 11 12 13 14\n";
        let ok = format!("{star}{square}");
        assert!(MeshData::from_obj_bytes("sq.obj", ok.as_bytes()).is_ok());
        let bad = format!("{star}f 1 2 3 4 5 6 7 8 9 10\n");
        let e = MeshData::from_obj_bytes("star.obj", bad.as_bytes()).unwrap_err();
        assert!(
            e.to_string().contains("line 11") && e.to_string().contains("not convex"),
            "{e}"
        );
        // A texture index with no `vt` lines at all.
        let e = MeshData::from_obj_bytes("t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/2 3/3\n")
            .unwrap_err();
        assert!(
            e.to_string().contains("line 4") && e.to_string().contains("0 `vt`"),
            "{e}"
        );
    }

    #[test]
    fn generated_shapes_have_orthonormal_frames() {
        for m in [
            MeshData::plane(2.0, 2.0, 1.0),
            MeshData::cuboid(Vec3::ONE),
            MeshData::uv_sphere(1.0, 16, 8),
            MeshData::torus(1.0, 0.3, 16, 8),
            MeshData::capsule_cylinder(0.5, 1.0, 0.1, 16),
        ] {
            check_frames(&m);
        }
    }

    #[test]
    fn generated_shapes_wind_counter_clockwise_seen_from_outside() {
        // The shadow pass culls by winding: a shape wound inside out would shadow itself.
        for m in [
            MeshData::plane(2.0, 2.0, 1.0),
            MeshData::cuboid(Vec3::ONE),
            MeshData::uv_sphere(1.0, 16, 8),
            MeshData::torus(1.0, 0.3, 16, 8),
            MeshData::capsule_cylinder(0.5, 1.0, 0.1, 16),
        ] {
            let mut checked = 0;
            for f in m.indices.chunks_exact(3) {
                let [a, b, c] = [f[0], f[1], f[2]].map(|i| v3(m.positions[i as usize]));
                let face = (b - a).cross(c - a);
                if face.length() < 1e-6 {
                    continue;
                }
                let n = v3(m.normals[f[0] as usize])
                    + v3(m.normals[f[1] as usize])
                    + v3(m.normals[f[2] as usize]);
                assert!(
                    face.dot(n) > 0.0,
                    "{}: face {f:?} {a} {b} {c} is wound against its normals {n}",
                    m.name.display()
                );
                checked += 1;
            }
            assert!(checked > 0);
        }
    }

    #[test]
    fn plane_tangent_follows_u_and_bitangent_follows_v() {
        let m = MeshData::plane(2.0, 2.0, 1.0);
        // u grows along +X, v along -Z; the normal is +Y.
        assert_eq!(m.tangents[0], [1.0, 0.0, 0.0, 1.0]);
        let b = v3(m.normals[0]).cross(Vec3::X) * m.tangents[0][3];
        assert!((b - Vec3::NEG_Z).length() < 1e-6);
    }

    #[test]
    fn mirrored_uvs_flip_handedness() {
        // Two quads side by side; the right one's u runs backwards (a mirrored island).
        let positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        let uvs = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [1.0, 0.0],
            [0.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0],
        ];
        let indices = vec![0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7];
        let m = MeshData::from_triangles("mirror", positions, None, Some(uvs), indices).unwrap();
        assert_eq!(m.tangents[0], [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(m.tangents[4], [-1.0, 0.0, 0.0, -1.0]);
        // Both halves agree on the bitangent: +Y, where v grows.
        for i in [0, 4] {
            let t = Vec3::new(m.tangents[i][0], m.tangents[i][1], m.tangents[i][2]);
            let b = v3(m.normals[i]).cross(t) * m.tangents[i][3];
            assert!((b - Vec3::Y).length() < 1e-6, "vertex {i}: {b}");
        }
    }

    #[test]
    fn degenerate_triangles_and_zero_uv_area_give_no_nan() {
        let positions = vec![
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let uvs = vec![[0.5, 0.5]; 6];
        let m = MeshData::from_triangles(
            "degenerate",
            positions,
            None,
            Some(uvs),
            vec![0, 1, 2, 3, 4, 5],
        )
        .unwrap();
        for t in &m.tangents {
            assert!(t.iter().all(|c| c.is_finite()));
        }
        for n in &m.normals {
            assert!(n.iter().all(|c| c.is_finite()));
        }
        check_frames(&m);
    }

    #[test]
    fn obj_without_normals_gets_smooth_ones_and_quads_are_triangulated() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 1 0 -1\nv 0 0 -1\nf 1 2 3 4\n";
        let m = MeshData::from_obj_bytes("quad.obj", obj).unwrap();
        assert_eq!(m.indices.len(), 6);
        assert!(!m.has_uvs);
        for n in &m.normals {
            assert!((v3(*n) - Vec3::Y).length() < 1e-6);
        }
    }

    #[test]
    fn bad_obj_errors_name_the_line() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 1 x 0\nf 1 2 3\n";
        let e = MeshData::from_obj_bytes("bad.obj", obj)
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.obj") && e.contains("line 3"), "{e}");
        let obj = b"mtllib x.mtl\nv 0 0 0 1 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n";
        let e = MeshData::from_obj_bytes("oob.obj", obj)
            .unwrap_err()
            .to_string();
        assert!(e.contains("oob.obj") && e.contains("line 5"), "{e}");
        let e = MeshData::from_obj_bytes("lines.obj", b"v 0 0 0\nv 1 0 0\nl 1 2\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no triangles"), "{e}");
    }

    #[test]
    fn obj_round_trips() {
        let m = MeshData::uv_sphere(1.0, 8, 4);
        let text = m.to_obj("test");
        let back = MeshData::from_obj_bytes("s.obj", text.as_bytes()).unwrap();
        assert_eq!(back.positions.len(), m.positions.len());
        assert_eq!(back.indices.len(), m.indices.len());
        // The same triangles, corner by corner (the parser may number vertices differently).
        for (a, b) in m.indices.iter().zip(&back.indices) {
            let (p, q) = (
                v3(m.positions[*a as usize]),
                v3(back.positions[*b as usize]),
            );
            assert!((p - q).length() < 1e-5);
        }
    }
}
