//! Entry points for fuzzing the input paths from bytes: the cargo-fuzz targets under `fuzz/`
//! call these, and `tests/fuzz_corpus.rs` replays the committed corpus through the same
//! functions on stable Rust, so every input a fuzzer ever found stays fixed. Each returns
//! whether the input was accepted; the point is that none panics, hangs or allocates beyond the
//! documented limits.

use crate::scene::{Channels, ImageData, MeshData, Scene};
use std::path::Path;

/// The files a fuzzed scene may name besides its bundle's: a small mesh and a small image.
fn fixed(rel: &str) -> Option<Vec<u8>> {
    match rel {
        "m.obj" => {
            Some(b"v 0 0 0\nv 1 0 0\nv 0 0 -1\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n".to_vec())
        }
        "t.png" => {
            let img = image::RgbImage::from_pixel(4, 4, image::Rgb([200, 100, 50]));
            crate::output::encode_png(Path::new("t.png"), &img).ok()
        }
        _ => None,
    }
}

/// In-memory files for a scene: the fixed ones, and any a bundle adds.
struct Files(Vec<(String, Vec<u8>)>);

impl crate::scene::file::Source for Files {
    fn read(&self, rel: &str, limit: u64, _what: &str) -> std::io::Result<Vec<u8>> {
        let f = self
            .0
            .iter()
            .find(|(n, _)| n == rel)
            .map(|(_, b)| b.clone())
            .or_else(|| fixed(rel))
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"))?;
        if f.len() as u64 > limit.max(1 << 20) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                "over the limit",
            ));
        }
        Ok(f)
    }
    fn show(&self, rel: &str) -> std::path::PathBuf {
        Path::new("<fuzz>").join(rel)
    }
}

/// A scene file's text (lossily UTF-8), with `m.obj` and `t.png` available to it.
pub fn scene_file(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(bytes);
    crate::scene::file::load_text(&text, Path::new("fuzz.toml"), &Files(Vec::new()), None).is_ok()
}

/// An OBJ file's bytes.
pub fn obj(bytes: &[u8]) -> bool {
    MeshData::from_obj_bytes("fuzz.obj", bytes).is_ok()
}

/// A texture map's bytes, as colour and as a first-channel map.
pub fn png(bytes: &[u8]) -> bool {
    let rgb = ImageData::decode("fuzz.png", bytes, Channels::Rgb).is_ok();
    let first = ImageData::decode("fuzz.png", bytes, Channels::First).is_ok();
    rgb && first
}

/// A .gltf or .glb file's bytes, with `t.png` beside it (buffers by data URI or GLB chunk).
pub fn gltf(bytes: &[u8]) -> bool {
    let files = Files(vec![("fuzz.gltf".into(), bytes.to_vec())]);
    crate::scene::gltf::load_from(&files, "fuzz.gltf", None).is_ok()
}

/// What separates the files of a bundle: three ASCII record separators.
pub const SEPARATOR: &[u8] = b"\x1e\x1e\x1e";

fn split<'a>(mut bytes: &'a [u8], sep: &'a [u8]) -> impl Iterator<Item = &'a [u8]> + 'a {
    let mut done = false;
    std::iter::from_fn(move || {
        if done {
            return None;
        }
        match bytes.windows(sep.len()).position(|w| w == sep) {
            Some(at) => {
                let part = &bytes[..at];
                bytes = &bytes[at + sep.len()..];
                Some(part)
            }
            None => {
                done = true;
                Some(bytes)
            }
        }
    })
}

/// The whole load pipeline from one bundle: the scene file's text, then files, each after a
/// [`SEPARATOR`] followed by its name and a newline (e.g. a mesh and a map the scene
/// names), all loaded as `Scene::load` would.
pub fn bundle(bytes: &[u8]) -> bool {
    let mut parts = split(bytes, SEPARATOR);
    let scene = parts.next().unwrap_or_default();
    let files = parts
        .filter_map(|p| {
            let newline = p.iter().position(|b| *b == b'\n')?;
            let name = String::from_utf8_lossy(&p[..newline]).trim().to_string();
            Some((name, p[newline + 1..].to_vec()))
        })
        .collect();
    let text = String::from_utf8_lossy(scene);
    let loaded: crate::Result<Scene> =
        crate::scene::file::load_text(&text, Path::new("fuzz.toml"), &Files(files), None);
    loaded.is_ok()
}
