//! Triangle meshes on the CPU: OBJ loading through tobj, smooth normals where the file has none,
//! per-vertex tangent frames, and a few generated shapes (used by the default scene and by tests).

use crate::error::{Error, Result};
use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};
use std::path::{Path, PathBuf};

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

impl MeshData {
    /// The attribute and index slices, for upload.
    pub fn vertices(&self) -> crate::gl::Vertices<'_> {
        crate::gl::Vertices {
            positions: &self.positions,
            normals: &self.normals,
            uvs: &self.uvs,
            tangents: &self.tangents,
            colors: &self.colors,
            indices: &self.indices,
        }
    }
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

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

    /// Parses a Wavefront OBJ file's bytes. Faces are triangulated; all groups and objects in the
    /// file become one mesh; `.mtl` files are ignored (materials come from the scene file).
    pub fn from_obj_bytes(name: impl Into<PathBuf>, bytes: &[u8]) -> Result<Self> {
        let name = name.into();
        check_obj_bytes(&name, bytes)?;
        let options = tobj::LoadOptions {
            triangulate: true,
            single_index: true,
            ..Default::default()
        };
        let text = sanitize_obj(bytes);
        check_faces(&text).map_err(|m| Error::mesh(&name, m))?;
        let bytes = text.as_bytes();
        // tobj is not expected to panic, but a malformed file must never take the program down.
        let parsed = std::panic::catch_unwind(|| {
            let mut reader = std::io::BufReader::new(bytes);
            tobj::load_obj_buf(&mut reader, &options, |_| {
                Ok((Vec::new(), Default::default()))
            })
        });
        let models = match parsed {
            Ok(Ok((models, _materials))) => models,
            Ok(Err(e)) => {
                let at = locate_obj_error(bytes, &e)
                    .map(|l| format!(" at line {l}"))
                    .unwrap_or_default();
                return Err(Error::mesh(
                    &name,
                    format!("is not a valid OBJ file: {e}{at}; fix or re-export the file"),
                ));
            }
            Err(_) => {
                return Err(Error::mesh(
                    &name,
                    "could not be parsed (the OBJ parser failed); re-export the file",
                ))
            }
        };
        let (mut positions, mut normals, mut uvs, mut indices) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut all_normals = true;
        let mut all_uvs = true;
        for m in &models {
            let mesh = &m.mesh;
            let count = mesh.positions.len() / 3;
            if count == 0 || mesh.indices.is_empty() {
                continue;
            }
            let base = positions.len() as u32;
            if positions.try_reserve(count).is_err() {
                return Err(Error::mesh(&name, "is too large for memory"));
            }
            positions.extend(mesh.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
            if mesh.normals.len() == count * 3 {
                normals.extend(mesh.normals.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
            } else {
                all_normals = false;
            }
            if mesh.texcoords.len() == count * 2 {
                uvs.extend(mesh.texcoords.chunks_exact(2).map(|p| [p[0], p[1]]));
            } else {
                all_uvs = false;
            }
            // tobj turns `l` (line) elements into triangles with a repeated index: drop those.
            for f in mesh.indices.chunks_exact(3) {
                if f[0] != f[1] && f[1] != f[2] && f[0] != f[2] {
                    indices.extend(f.iter().map(|i| i + base));
                }
            }
        }
        if indices.is_empty() {
            return Err(Error::mesh(
                &name,
                "has no triangles (only points or lines?); pbr-gl renders surfaces: give it faces (`f` lines)",
            ));
        }
        Self::from_triangles(
            name,
            positions,
            all_normals.then_some(normals),
            all_uvs.then_some(uvs),
            indices,
        )
    }

    /// Reads and parses an OBJ file.
    pub fn load_obj(path: &Path) -> Result<Self> {
        let bytes = crate::input::read_limited(path, MAX_OBJ_BYTES as u64, "an OBJ mesh").map_err(
            |source| Error::Read {
                path: path.to_path_buf(),
                source,
            },
        )?;
        Self::from_obj_bytes(path, &bytes)
    }

    /// Writes the mesh as OBJ text (v, vt, vn, f with shared indices), deterministically.
    pub fn to_obj(&self, header: &str) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        for line in header.lines() {
            let _ = writeln!(s, "# {line}");
        }
        for p in &self.positions {
            let _ = writeln!(s, "v {} {} {}", fmt(p[0]), fmt(p[1]), fmt(p[2]));
        }
        for t in &self.uvs {
            let _ = writeln!(s, "vt {} {}", fmt(t[0]), fmt(t[1]));
        }
        for n in &self.normals {
            let _ = writeln!(s, "vn {} {} {}", fmt(n[0]), fmt(n[1]), fmt(n[2]));
        }
        for f in self.indices.chunks_exact(3) {
            let (a, b, c) = (f[0] + 1, f[1] + 1, f[2] + 1);
            let _ = writeln!(s, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}");
        }
        s
    }

    /// Axis-aligned bounds (min, max) of the positions.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(v3(*p)), hi.max(v3(*p))),
        )
    }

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

/// Prepares OBJ text for the parser, keeping every line where it was (so that error line
/// numbers stay true). Materials come from the scene file, so `mtllib` and `usemtl` lines are
/// blanked (their names are often in Latin-1, or empty); per-vertex colours (`v x y z r g b`) are
/// dropped, since files that give them for some vertices only are common; bytes that are not
/// UTF-8 (names in legacy encodings) become U+FFFD — inside a number they still fail to parse.
/// What makes a file no OBJ at all, before parsing: its size, binary contents, UTF-16.
fn check_obj_bytes(name: &Path, bytes: &[u8]) -> Result<()> {
    if bytes.len() > MAX_OBJ_BYTES {
        return Err(Error::mesh(
            name,
            format!(
                "is {} MiB, over the limit of {} MiB; decimate or split the mesh",
                bytes.len() >> 20,
                MAX_OBJ_BYTES >> 20
            ),
        ));
    }
    if let Some(kind) = binary_kind(bytes) {
        return Err(Error::mesh(
            name,
            format!("is not an OBJ file: it is {kind}; give a Wavefront OBJ (text) mesh"),
        ));
    }
    if bytes.starts_with(&[0xfe, 0xff]) || bytes.starts_with(&[0xff, 0xfe]) {
        return Err(Error::mesh(
            name,
            "is UTF-16 text; OBJ files must be ASCII or UTF-8: re-save it as UTF-8",
        ));
    }
    Ok(())
}

/// Whether most of the faces (by area) wind clockwise seen from the side their vertex normals
/// point to.
fn wound_against(positions: &[[f32; 3]], normals: &[[f32; 3]], indices: &[u32]) -> bool {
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

/// What a binary file given as a mesh is, by its first bytes (an OBJ is text).
fn binary_kind(bytes: &[u8]) -> Option<&'static str> {
    const MAGIC: [(&[u8], &str); 7] = [
        (b"\x89PNG", "a PNG image"),
        (b"\xff\xd8\xff", "a JPEG image"),
        (b"glTF", "a binary glTF (.glb) file"),
        (b"\x76\x2f\x31\x01", "an OpenEXR image"),
        (b"PK\x03\x04", "a ZIP archive"),
        (b"\x7fELF", "a program"),
        (b"#?RADIANCE", "a Radiance HDR image"),
    ];
    if let Some((_, kind)) = MAGIC.iter().find(|(m, _)| bytes.starts_with(m)) {
        return Some(kind);
    }
    // Text has no NUL bytes; UTF-16 (which has) is reported separately.
    let head = &bytes[..bytes.len().min(4096)];
    let utf16 = bytes.starts_with(&[0xfe, 0xff]) || bytes.starts_with(&[0xff, 0xfe]);
    (!utf16 && head.contains(&0)).then_some("binary data, not text")
}

/// Checks what tobj lets through: every face's texture and normal indices must exist (a `vt`
/// index with no `vt` lines at all was accepted), and a face of more than three vertices must be
/// convex (tobj triangulates every face as a fan, right only for convex ones; the polygon is
/// projected on the plane of its Newell normal, and convex means every turn has one sign).
fn check_faces(text: &str) -> std::result::Result<(), String> {
    let mut v: Vec<Vec3> = Vec::new();
    let (mut vt, mut vn) = (0i64, 0i64);
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let c: Vec<f32> = words.take(3).filter_map(|w| w.parse().ok()).collect();
                v.push(if c.len() == 3 {
                    Vec3::new(c[0], c[1], c[2])
                } else {
                    Vec3::ZERO
                });
            }
            Some("vt") => vt += 1,
            Some("vn") => vn += 1,
            Some("f") => {
                let mut corners = Vec::new();
                for w in words {
                    let mut parts = w.split('/');
                    let p = parts.next().and_then(|i| i.parse::<i64>().ok());
                    for (index, count, what) in [(parts.next(), vt, "vt"), (parts.next(), vn, "vn")]
                    {
                        let Some(i) = index.filter(|i| !i.is_empty()) else {
                            continue;
                        };
                        let i: i64 = i.parse().unwrap_or(0);
                        if i == 0 || i > count || -i > count {
                            return Err(format!(
                                "line {}: the face refers to `{what}` {i}, but the file has {count} `{what}` lines before it; fix the face",
                                n + 1
                            ));
                        }
                    }
                    let at = p.map(|i| if i < 0 { v.len() as i64 + i } else { i - 1 });
                    if let Some(c) = at.and_then(|a| v.get(usize::try_from(a).ok()?)) {
                        corners.push(*c);
                    }
                }
                if corners.len() > 3 && !convex(&corners) {
                    return Err(format!(
                        "line {}: a face of {} vertices is not convex, and a fan of triangles \
                         would cover the wrong area; triangulate the mesh when exporting it",
                        n + 1,
                        corners.len()
                    ));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

fn convex(p: &[Vec3]) -> bool {
    let k = p.len();
    let mut normal = Vec3::ZERO;
    for i in 0..k {
        let (a, b) = (p[i], p[(i + 1) % k]);
        normal += Vec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    if normal.length_squared() < 1e-30 {
        return true; // degenerate: nothing to cover either way
    }
    let scale = p.iter().map(|q| q.length()).fold(1.0f32, f32::max);
    (0..k).all(|i| {
        let (a, b, c) = (p[i], p[(i + 1) % k], p[(i + 2) % k]);
        (b - a).cross(c - b).dot(normal) >= -1e-6 * scale * scale * normal.length()
    })
}

fn sanitize_obj(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let body = line.trim_end_matches(['\n', '\r']);
        let ending = &line[body.len()..];
        let mut words = body.split_whitespace();
        match words.next() {
            Some("mtllib") | Some("usemtl") => {}
            Some("v") => {
                let fields: Vec<&str> = words.collect();
                if fields.len() >= 6 {
                    out.push_str("v ");
                    out.push_str(&fields[..3].join(" "));
                } else {
                    out.push_str(body);
                }
            }
            _ => out.push_str(body),
        }
        out.push_str(ending);
    }
    out
}

/// Formats a float for OBJ output: shortest text that round-trips, `-0` written as `0`.
fn fmt(v: f32) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    let r = (v * 1e6).round() / 1e6;
    format!("{r}")
}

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

/// Finds the line a tobj error most likely refers to, by re-checking the lines of the kind the
/// error names. tobj does not report line numbers itself.
fn locate_obj_error(bytes: &[u8], error: &tobj::LoadError) -> Option<usize> {
    use tobj::LoadError as E;
    let text = String::from_utf8_lossy(bytes);
    let (prefix, fields): (&str, std::ops::RangeInclusive<usize>) = match error {
        E::PositionParseError => ("v", 3..=4),
        E::NormalParseError => ("vn", 3..=3),
        E::TexcoordParseError => ("vt", 1..=3),
        E::FaceParseError
        | E::InvalidPolygon
        | E::FaceVertexOutOfBounds
        | E::FaceTexCoordOutOfBounds
        | E::FaceNormalOutOfBounds => ("f", 3..=usize::MAX),
        _ => return None,
    };
    let (mut nv, mut nvt, mut nvn) = (0i64, 0i64, 0i64);
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let Some(head) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        match head {
            "v" => nv += 1,
            "vt" => nvt += 1,
            "vn" => nvn += 1,
            _ => {}
        }
        if head != prefix {
            continue;
        }
        if !fields.contains(&rest.len()) {
            return Some(i + 1);
        }
        if prefix == "f" {
            for w in &rest {
                let parts: Vec<&str> = w.split('/').collect();
                for (k, p) in parts.iter().enumerate() {
                    if p.is_empty() && k > 0 {
                        continue;
                    }
                    let count = [nv, nvt, nvn][k.min(2)];
                    match p.parse::<i64>() {
                        Ok(ix) if ix > 0 && ix <= count => {}
                        Ok(ix) if ix < 0 && -ix <= count => {}
                        _ => return Some(i + 1),
                    }
                }
            }
        } else if rest.iter().any(|w| w.parse::<f32>().is_err()) {
            return Some(i + 1);
        }
    }
    None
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
