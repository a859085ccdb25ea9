//! Generated shapes: the default scene's and the tests' plane, box, sphere, torus and capsule.

use super::MeshData;
use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

impl MeshData {
    /// A flat rectangle in the XZ plane, facing +Y, centred on the origin, with UVs repeated
    /// `uv_repeat` times across it.
    pub fn plane(size_x: f32, size_z: f32, uv_repeat: f32) -> Self {
        let (x, z) = (size_x / 2.0, size_z / 2.0);
        let positions = vec![[-x, 0.0, z], [x, 0.0, z], [x, 0.0, -z], [-x, 0.0, -z]];
        let r = uv_repeat;
        let uvs = vec![[0.0, 0.0], [r, 0.0], [r, r], [0.0, r]];
        let normals = vec![[0.0, 1.0, 0.0]; 4];
        Self::from_triangles(
            "plane",
            positions,
            Some(normals),
            Some(uvs),
            vec![0, 1, 2, 0, 2, 3],
        )
        .expect("a plane is a valid mesh")
    }

    /// A box centred on the origin with flat faces, each face mapped to the whole unit UV square.
    pub fn cuboid(size: Vec3) -> Self {
        let h = size / 2.0;
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut uvs = Vec::new();
        let mut indices = Vec::new();
        // (normal, u axis, v axis): u x v = normal, so faces wind counter-clockwise from outside.
        let faces = [
            (Vec3::X, Vec3::NEG_Z, Vec3::Y),
            (Vec3::NEG_X, Vec3::Z, Vec3::Y),
            (Vec3::Y, Vec3::X, Vec3::NEG_Z),
            (Vec3::NEG_Y, Vec3::X, Vec3::Z),
            (Vec3::Z, Vec3::X, Vec3::Y),
            (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
        ];
        for (n, u, v) in faces {
            let base = positions.len() as u32;
            for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let p = (n + u * su + v * sv) * h;
                positions.push(p.to_array());
                normals.push(n.to_array());
                uvs.push([(su + 1.0) / 2.0, (sv + 1.0) / 2.0]);
            }
            indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
        Self::from_triangles("cuboid", positions, Some(normals), Some(uvs), indices)
            .expect("a cuboid is a valid mesh")
    }

    /// A UV sphere of `radius` centred on the origin: `segments` around, `rings` from pole to pole.
    pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Self {
        Self::surface_of_revolution("uv_sphere", segments, rings, |t| {
            let phi = PI * t;
            (
                radius * phi.sin(),
                -radius * phi.cos(),
                Vec2::new(phi.sin(), -phi.cos()),
            )
        })
    }

    /// A torus around the Y axis: ring radius `major`, tube radius `minor`.
    pub fn torus(major: f32, minor: f32, segments: u32, sides: u32) -> Self {
        Self::surface_of_revolution("torus", segments, sides, |t| {
            let a = TAU * t + PI;
            let (s, c) = a.sin_cos();
            (major + minor * c, minor * s, Vec2::new(c, s))
        })
    }

    /// A closed cylinder around the Y axis, from y = 0 to y = height, with a rounded rim of
    /// radius `bevel` (so that the light catches its edges).
    pub fn capsule_cylinder(radius: f32, height: f32, bevel: f32, segments: u32) -> Self {
        // Profile: centre of the bottom cap → rim arc → side → rim arc → centre of the top cap.
        let arc = 6u32;
        let mut profile: Vec<(f32, f32, Vec2)> = vec![(0.0, 0.0, Vec2::new(0.0, -1.0))];
        for i in 0..=arc {
            let a = -PI / 2.0 + (PI / 2.0) * i as f32 / arc as f32;
            let (s, c) = a.sin_cos();
            profile.push((
                radius - bevel + bevel * c,
                bevel + bevel * s,
                Vec2::new(c, s),
            ));
        }
        for i in 0..=arc {
            let a = (PI / 2.0) * i as f32 / arc as f32;
            let (s, c) = a.sin_cos();
            profile.push((
                radius - bevel + bevel * c,
                height - bevel + bevel * s,
                Vec2::new(c, s),
            ));
        }
        profile.push((0.0, height, Vec2::new(0.0, 1.0)));
        let steps = profile.len() as u32 - 1;
        Self::surface_of_revolution("capsule_cylinder", segments, steps, |t| {
            let i = (t * steps as f32).round() as usize;
            profile[i.min(profile.len() - 1)]
        })
    }

    /// Revolves a profile around the Y axis. `profile(t)` for t in 0..=1 gives (radius, y,
    /// outward normal in the (radius, y) plane). u runs around (0..1), v along the profile.
    fn surface_of_revolution(
        name: &str,
        segments: u32,
        steps: u32,
        profile: impl Fn(f32) -> (f32, f32, Vec2),
    ) -> Self {
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut uvs = Vec::new();
        for j in 0..=steps {
            let t = j as f32 / steps as f32;
            let (r, y, n) = profile(t);
            for i in 0..=segments {
                let u = i as f32 / segments as f32;
                let a = TAU * u;
                // Counter-clockwise seen from +Y means u grows towards -Z from +X.
                let (s, c) = a.sin_cos();
                positions.push([r * c, y, -r * s]);
                normals.push(
                    Vec3::new(n.x * c, n.y, -n.x * s)
                        .normalize_or(Vec3::Y)
                        .to_array(),
                );
                uvs.push([u, t]);
            }
        }
        let row = segments + 1;
        let mut indices = Vec::new();
        for j in 0..steps {
            for i in 0..segments {
                let a = j * row + i;
                let b = a + 1;
                let c = a + row;
                let d = c + 1;
                indices.extend([a, b, d, a, d, c]);
            }
        }
        Self::from_triangles(name, positions, Some(normals), Some(uvs), indices)
            .expect("a surface of revolution is a valid mesh")
    }
}
