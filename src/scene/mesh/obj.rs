//! Wavefront OBJ in and out: what makes a file no OBJ at all, the faces checked and the
//! parser's errors located by line, through tobj; and a mesh written back as OBJ.

use super::MeshData;
use super::MAX_OBJ_BYTES;
use crate::error::{Error, Result};
use glam::Vec3;
use std::path::{Path, PathBuf};

impl MeshData {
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
}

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

/// Prepares OBJ text for the parser, keeping every line where it was (so that error line
/// numbers stay true). Materials come from the scene file, so `mtllib` and `usemtl` lines are
/// blanked (their names are often in Latin-1, or empty); per-vertex colours (`v x y z r g b`) are
/// dropped, since files that give them for some vertices only are common; bytes that are not
/// UTF-8 (names in legacy encodings) become U+FFFD — inside a number they still fail to parse.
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
