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

impl crate::scene::source::Source for Files {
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

/// Reads choices from fuzz bytes: each call takes what it needs, zeros once they run out.
struct Choices<'a>(&'a [u8]);

impl Choices<'_> {
    fn byte(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }

    /// 0..n.
    fn below(&mut self, n: usize) -> usize {
        self.byte() as usize % n.max(1)
    }

    /// A number from the edges that broke things before: ranges' ends, negatives, the half
    /// floats' largest, past f32, tiny.
    fn number(&mut self) -> f64 {
        const EDGES: [f64; 16] = [
            0.0, 1.0, 0.5, -1.0, 2.0, 5.0, -3.0, 1e-7, 65504.0, 65600.0, 1e30, 3e38, 1e39, -1e39,
            0.001, 100.0,
        ];
        EDGES[self.below(EDGES.len())]
    }

    fn numbers(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.number()).collect()
    }

    fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    /// True once in sixteen: how often a value is taken from the edges instead of the valid
    /// range, so that most documents get past the first check.
    fn rare(&mut self) -> bool {
        self.byte() < 16
    }
}

/// A number in 0..1, or (rarely) one from the edges.
fn unit(c: &mut Choices) -> f64 {
    if c.rare() {
        c.number()
    } else {
        c.byte() as f64 / 255.0
    }
}

/// `valid`, or (rarely) a number from the edges.
fn edge_or(c: &mut Choices, valid: f64) -> f64 {
    if c.rare() {
        c.number()
    } else {
        valid
    }
}

/// The nodes (JSON objects) and the scene's roots: mostly a tree (children after their parent,
/// each taken once), sometimes any node — shared children, cycles, indices past the end.
fn nodes_json(c: &mut Choices) -> (Vec<String>, Vec<String>) {
    let n = 1 + c.below(12);
    let (mut nodes, mut taken) = (Vec::new(), Vec::<usize>::new());
    for i in 0..n {
        let mut fields = Vec::new();
        if c.flag() {
            fields.push("\"mesh\": 0".to_string());
        }
        let mut kids: Vec<String> = Vec::new();
        for _ in 0..c.below(3) {
            let k = if c.rare() {
                c.below(n + 1)
            } else {
                i + 1 + c.below(n)
            };
            if k < n && !taken.contains(&k) || c.rare() {
                taken.push(k);
                kids.push(k.to_string());
            }
        }
        if !kids.is_empty() {
            fields.push(format!("\"children\": [{}]", kids.join(", ")));
        }
        match c.below(8) {
            0 => fields.push(format!("\"translation\": {:?}", c.numbers(3))),
            1 => fields.push(format!("\"scale\": {:?}", c.numbers(3))),
            2 if c.rare() => fields.push(format!("\"matrix\": {:?}", c.numbers(16))),
            3 => fields.push(format!(
                "\"translation\": [{}, 0.0, 0.0]",
                c.byte() as f64 / 16.0
            )),
            _ => {}
        }
        if c.below(4) == 0 {
            fields.push("\"camera\": 0".into());
        }
        if c.below(4) == 0 {
            fields.push("\"extensions\": {\"KHR_lights_punctual\": {\"light\": 0}}".into());
        }
        nodes.push(format!("{{{}}}", fields.join(", ")));
    }
    let mut roots: Vec<String> = (0..n)
        .filter(|i| !taken.contains(i))
        .map(|i| i.to_string())
        .collect();
    if c.rare() {
        roots.push(c.below(n + 1).to_string());
    }
    (nodes, roots)
}

/// A KHR_texture_transform extension (a quarter of the time), or nothing.
fn transform_json(c: &mut Choices) -> String {
    if c.below(4) == 0 {
        format!(
            ", \"extensions\": {{\"KHR_texture_transform\": {{\"offset\": {:?}, \"scale\": {:?}, \"rotation\": {}}}}}",
            c.numbers(2),
            c.numbers(2),
            c.number()
        )
    } else {
        String::new()
    }
}

/// The one material: every factor, every texture slot (all `t.png`), alpha mode and strength.
fn material_json(c: &mut Choices) -> String {
    let (base, normal) = (transform_json(c), transform_json(c));
    let f: Vec<f64> = (0..6).map(|_| unit(c)).collect();
    let scale = edge_or(c, 1.0);
    let e: Vec<f64> = (0..4).map(|_| unit(c)).collect();
    format!(
        "{{\"pbrMetallicRoughness\": {{\"baseColorFactor\": [{}, {}, {}, {}], \"metallicFactor\": {}, \"roughnessFactor\": {}, \
          \"baseColorTexture\": {{\"index\": 0{base}}}, \"metallicRoughnessTexture\": {{\"index\": 0}}}}, \
          \"normalTexture\": {{\"index\": 0, \"scale\": {scale}{normal}}}, \"occlusionTexture\": {{\"index\": 0, \"strength\": {}}}, \
          \"emissiveTexture\": {{\"index\": 0}}, \"emissiveFactor\": [{}, {}, {}], \"alphaMode\": \"{}\", \"alphaCutoff\": {}, \
          \"doubleSided\": {}, \"extensions\": {{\"KHR_materials_emissive_strength\": {{\"emissiveStrength\": {}}}}}}}",
        f[0], f[1], f[2], f[3], f[4], f[5], e[0], e[1], e[2], e[3],
        ["OPAQUE", "MASK", "BLEND"][c.below(3)],
        edge_or(c, 0.5),
        c.flag(),
        edge_or(c, 1.0)
    )
}

/// The one camera, perspective or orthographic.
fn camera_json(c: &mut Choices) -> String {
    if c.below(3) == 0 {
        let (yfov, znear) = (edge_or(c, 0.8), edge_or(c, 0.01));
        let zfar = match c.flag() {
            true => format!(", \"zfar\": {}", edge_or(c, 100.0)),
            false => String::new(),
        };
        let aspect = match c.flag() {
            true => format!(", \"aspectRatio\": {}", edge_or(c, 1.5)),
            false => String::new(),
        };
        format!("{{\"type\": \"perspective\", \"perspective\": {{\"yfov\": {yfov}, \"znear\": {znear}{zfar}{aspect}}}}}")
    } else {
        let m: Vec<f64> = [2.0, 2.0, 0.01, 50.0]
            .iter()
            .map(|v| edge_or(c, *v))
            .collect();
        format!(
            "{{\"type\": \"orthographic\", \"orthographic\": {{\"xmag\": {}, \"ymag\": {}, \"znear\": {}, \"zfar\": {}}}}}",
            m[0], m[1], m[2], m[3]
        )
    }
}

/// The one KHR_lights_punctual light.
fn light_json(c: &mut Choices) -> String {
    let kind = ["point", "spot", "directional"][c.below(3)];
    let rgb: Vec<f64> = (0..3).map(|_| unit(c)).collect();
    let intensity = edge_or(c, 10.0);
    let range = match c.flag() {
        true => format!(", \"range\": {}", edge_or(c, 5.0)),
        false => String::new(),
    };
    let (inner, outer) = (unit(c) * 0.5, 0.5 + unit(c));
    format!(
        "{{\"type\": \"{kind}\", \"color\": [{}, {}, {}], \"intensity\": {intensity}{range}, \"spot\": {{\"innerConeAngle\": {inner}, \"outerConeAngle\": {outer}}}}}",
        rgb[0], rgb[1], rgb[2]
    )
}

/// A glTF document built from fuzz bytes (the structure-aware mode): node graphs with shared
/// children, cycles and deep chains, materials with factors in and out of range, texture
/// transforms, cameras and lights with edge values, over one valid triangle buffer and `t.png`
/// — so the fuzzer spends its time in the checks and conversions, not in the JSON parser.
pub fn gltf_json(bytes: &[u8]) -> String {
    use base64::Engine;
    let mut c = Choices(bytes);
    let p: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let mut bin: Vec<u8> = bytemuck::cast_slice(&p).to_vec();
    let uv: [f32; 6] = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    bin.extend(bytemuck::cast_slice(&uv));
    bin.extend([0u16, 1, 2].iter().flat_map(|i| i.to_le_bytes()));
    bin.extend([0u8; 2]);
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let (nodes, roots) = nodes_json(&mut c);
    let material = material_json(&mut c);
    let camera = camera_json(&mut c);
    let light = light_json(&mut c);
    let sampler = format!(
        "{{\"magFilter\": {}, \"minFilter\": {}, \"wrapS\": {}, \"wrapT\": {}}}",
        [9728, 9729][c.below(2)],
        [9728, 9729, 9984, 9985, 9986, 9987][c.below(6)],
        [33071, 33648, 10497][c.below(3)],
        [33071, 33648, 10497][c.below(3)]
    );
    let version = if c.rare() {
        ["2.1", "1.0"][c.below(2)]
    } else {
        "2.0"
    };
    let mode = if c.rare() {
        [5, 6, 0, 1][c.below(4)]
    } else {
        4
    };
    let image = if c.rare() {
        ["../t.png", "missing.png", "%2e%2e/t.png"][c.below(3)]
    } else {
        "t.png"
    };
    let offset = if c.rare() { 1 } else { 0 };
    format!(
        "{{\"asset\": {{\"version\": \"{version}\"}}, \"extensionsUsed\": [\"KHR_lights_punctual\", \"KHR_texture_transform\", \"KHR_materials_emissive_strength\"], \
          \"scene\": 0, \"scenes\": [{{\"nodes\": [{}]}}], \"nodes\": [{}], \
          \"meshes\": [{{\"primitives\": [{{\"attributes\": {{\"POSITION\": 0, \"TEXCOORD_0\": 1}}, \"indices\": 2, \"material\": 0, \"mode\": {mode}}}]}}], \
          \"materials\": [{material}], \"textures\": [{{\"source\": 0, \"sampler\": 0}}], \"samplers\": [{sampler}], \"images\": [{{\"uri\": \"{image}\"}}], \
          \"cameras\": [{camera}], \"extensions\": {{\"KHR_lights_punctual\": {{\"lights\": [{light}]}}}}, \
          \"accessors\": [{{\"bufferView\": 0, \"componentType\": 5126, \"count\": 3, \"type\": \"VEC3\", \"min\": [0.0, 0.0, 0.0], \"max\": [1.0, 1.0, 0.0]}}, \
                          {{\"bufferView\": 1, \"componentType\": 5126, \"count\": 3, \"type\": \"VEC2\"}}, \
                          {{\"bufferView\": 2, \"componentType\": 5123, \"count\": 3, \"type\": \"SCALAR\", \"byteOffset\": {offset}}}], \
          \"bufferViews\": [{{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 36}}, {{\"buffer\": 0, \"byteOffset\": 36, \"byteLength\": 24}}, {{\"buffer\": 0, \"byteOffset\": 60, \"byteLength\": 6}}], \
          \"buffers\": [{{\"byteLength\": {}, \"uri\": \"{uri}\"}}]}}",
        roots.join(", "),
        nodes.join(", "),
        bin.len()
    )
}

/// The structure-aware glTF target: a document built by [`gltf_json`] from the bytes, loaded
/// and then checked as a scene (settings, budget, framing) as the command line would.
pub fn gltf_structured(bytes: &[u8]) -> bool {
    let json = gltf_json(bytes);
    let files = Files(vec![("fuzz.gltf".into(), json.into_bytes())]);
    let scene = crate::scene::gltf::load_from(&files, "fuzz.gltf", None).and_then(|g| {
        Scene::from_loaded_gltf(g, Path::new("fuzz.gltf"), None, crate::scene::Look::Viewer)
    });
    match scene {
        Ok(s) => {
            s.render.validate().is_ok() && s.camera.validate().is_ok() && s.camera_sees_objects()
        }
        Err(_) => false,
    }
}
