//! glTF features on a .glb this test writes itself: quads seen from above through an
//! orthographic glTF camera, each feature switched on and off, and checked by a pixel it must
//! change — by the amount computed here where the amount is known exactly. The malformed
//! files after it are each run through the binary: a non-zero exit, the JSON pointer of the
//! culprit, and no output file.

mod common;

use common::*;
use serde_json::{json, Value};
use std::path::Path;

/// A .glb under construction: its JSON arrays and its binary chunk.
#[derive(Default)]
struct Glb {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
    materials: Vec<Value>,
    nodes: Vec<Value>,
    images: Vec<Value>,
    textures: Vec<Value>,
    samplers: Vec<Value>,
    lights: Vec<Value>,
}

impl Glb {
    fn view(&mut self, bytes: &[u8]) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        self.views
            .push(json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()}));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    fn floats(&mut self, data: &[f32], ty: &str, minmax: bool) -> usize {
        let n = match ty {
            "VEC2" => 2,
            "VEC3" => 3,
            _ => 4,
        };
        let view = self.view(bytemuck::cast_slice(data));
        let mut a =
            json!({"bufferView": view, "componentType": 5126, "count": data.len() / n, "type": ty});
        if minmax {
            let col = |k: usize| data.iter().skip(k).step_by(n).copied();
            let lo: Vec<f32> = (0..n).map(|k| col(k).fold(f32::MAX, f32::min)).collect();
            let hi: Vec<f32> = (0..n).map(|k| col(k).fold(f32::MIN, f32::max)).collect();
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// A quad in the XZ plane facing +Y, `size` wide, centred at the origin, uv 0..`u1` x 0..1.
    /// `indices`: component type of the indices, or 0 for a non-indexed primitive.
    fn quad(&mut self, size: f32, u1: f32, indices: u32, extra: Value, material: usize) -> usize {
        let h = size / 2.0;
        // Corners: (-h,-h) (h,-h) (h,h) (-h,h) in (x, z); seen from +Y, counter-clockwise
        // means x then -z.
        let corners = [[-h, h], [h, h], [h, -h], [-h, -h]];
        let uvs = [[0.0, 1.0], [u1, 1.0], [u1, 0.0], [0.0, 0.0]];
        let order: Vec<usize> = if indices == 0 {
            vec![0, 1, 2, 0, 2, 3]
        } else {
            vec![0, 1, 2, 3]
        };
        let p: Vec<f32> = order
            .iter()
            .flat_map(|&i| [corners[i][0], 0.0, corners[i][1]])
            .collect();
        let n: Vec<f32> = order.iter().flat_map(|_| [0.0, 1.0, 0.0]).collect();
        let t: Vec<f32> = order.iter().flat_map(|&i| uvs[i]).collect();
        let mut attributes = json!({
            "POSITION": self.floats(&p, "VEC3", true),
            "NORMAL": self.floats(&n, "VEC3", false),
            "TEXCOORD_0": self.floats(&t, "VEC2", false),
        });
        for (k, v) in extra.as_object().into_iter().flatten() {
            attributes[k] = v.clone();
        }
        let mut prim = json!({"attributes": attributes, "material": material});
        let tri = [0u32, 1, 2, 0, 2, 3];
        let bytes: Vec<u8> = match indices {
            5121 => tri.iter().map(|&i| i as u8).collect(),
            5123 => tri.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
            5125 => tri.iter().flat_map(|&i| i.to_le_bytes()).collect(),
            _ => Vec::new(),
        };
        if indices != 0 {
            let view = self.view(&bytes);
            self.accessors.push(
                json!({"bufferView": view, "componentType": indices, "count": 6, "type": "SCALAR"}),
            );
            prim["indices"] = json!(self.accessors.len() - 1);
        }
        self.meshes.push(json!({"primitives": [prim]}));
        self.meshes.len() - 1
    }

    /// A 2x1 PNG texture (left texel, right texel), sampled nearest and clamped.
    fn texture(&mut self, left: [u8; 4], right: [u8; 4]) -> usize {
        let img =
            image::RgbaImage::from_fn(2, 1, |x, _| image::Rgba(if x == 0 { left } else { right }));
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        let view = self.view(&png);
        self.images
            .push(json!({"bufferView": view, "mimeType": "image/png"}));
        self.samplers
            .push(json!({"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}));
        let i = self.images.len() - 1;
        self.textures.push(json!({"source": i, "sampler": i}));
        i
    }

    fn material(&mut self, m: Value) -> usize {
        self.materials.push(m);
        self.materials.len() - 1
    }

    fn node(&mut self, n: Value) {
        self.nodes.push(n);
    }

    /// A directional light straight down (light 0) and the orthographic camera 5 above the
    /// origin, looking down (screen up = −Z).
    fn sun_and_camera_above(&mut self) {
        self.lights
            .push(json!({"type": "directional", "intensity": 2.0}));
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let down = [-h, 0.0, 0.0, h]; // −90° about X: −Z becomes −Y
        self.node(json!({"extensions": {"KHR_lights_punctual": {"light": 0}}, "rotation": down}));
        self.node(json!({"camera": 0, "rotation": down, "translation": [0.0, 5.0, 0.0]}));
    }

    fn bytes(mut self) -> Vec<u8> {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let roots: Vec<usize> = (0..self.nodes.len()).collect();
        let mut doc = json!({
            "asset": {"version": "2.0"},
            "extensionsUsed": ["KHR_lights_punctual", "KHR_texture_transform", "KHR_materials_emissive_strength"],
            "scene": 0,
            "scenes": [{"nodes": roots}],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "materials": self.materials,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [{"byteLength": self.bin.len()}],
            "cameras": [{"type": "orthographic", "orthographic": {"xmag": 3.0, "ymag": 3.0, "znear": 0.1, "zfar": 20.0}}],
            "extensions": {"KHR_lights_punctual": {"lights": self.lights}},
        });
        if !self.images.is_empty() {
            doc["images"] = json!(self.images);
            doc["textures"] = json!(self.textures);
            doc["samplers"] = json!(self.samplers);
        }
        let mut text = serde_json::to_vec(&doc).unwrap();
        while text.len() % 4 != 0 {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + 8 + self.bin.len();
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out
    }
}

/// Which features the test scene has on.
#[derive(Clone, Copy, Default)]
struct On {
    transform: bool,
    mirror: bool,
    colors: bool,
    emissive: bool,
    mask: bool,
    /// The spot light's range (`None`: no spot at all, `Some(0.0)`: a spot without range).
    spot_range: Option<f32>,
}

/// Where each feature's quad lies (x, z centre), seen from above.
const TRANSFORM_AT: [f32; 2] = [-2.0, -2.0];
const MIRROR_AT: [f32; 2] = [0.0, -2.0];
const COLORS_AT: [f32; 2] = [2.0, -2.0];
const EMISSIVE_AT: [f32; 2] = [-2.0, 0.5];
const MASK_AT: [f32; 2] = [0.5, 0.5];
const SPOT_AT: [f32; 2] = [2.0, 2.0];
const SPOT_HEIGHT: f32 = 1.5;

fn scene_glb(on: On) -> Vec<u8> {
    let mut g = Glb::default();
    let grey = g.material(json!({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9}}));
    let floor = g.quad(6.0, 1.0, 0, json!({}), grey);
    g.node(json!({"mesh": floor, "translation": [0.0, -0.02, 0.0]}));
    // Texture transform: uv 0..0.5 reads the red texel; offset 0.5 moves it to the green one.
    let rg = g.texture([255, 0, 0, 255], [0, 255, 0, 255]);
    let mut info = json!({"index": rg});
    if on.transform {
        info["extensions"] = json!({"KHR_texture_transform": {"offset": [0.5, 0.0]}});
    }
    let m = g.material(
        json!({"pbrMetallicRoughness": {"baseColorTexture": info, "metallicFactor": 0.0}}),
    );
    let q = g.quad(1.0, 0.5, 5121, json!({}), m);
    g.node(json!({"mesh": q, "translation": [TRANSFORM_AT[0], 0.0, TRANSFORM_AT[1]]}));
    // A single-sided white quad: mirrored by its node, it must still face up (and show).
    let white = g.material(json!({"pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0}, "doubleSided": false}));
    let q = g.quad(1.0, 1.0, 5125, json!({}), white);
    let scale = if on.mirror {
        [-1.0, 1.0, 1.0]
    } else {
        [1.0, 1.0, 1.0]
    };
    g.node(json!({"mesh": q, "translation": [MIRROR_AT[0], 0.0, MIRROR_AT[1]], "scale": scale}));
    // Vertex colours: all blue, given as a sparse accessor over no buffer view (zeros).
    let extra = if on.colors {
        let idx = g.view(&[0u8, 1, 2, 3]);
        let blue: Vec<f32> = (0..4).flat_map(|_| [0.1, 0.2, 1.0, 1.0]).collect();
        let vals = g.view(bytemuck::cast_slice(&blue));
        g.accessors.push(json!({"componentType": 5126, "count": 4, "type": "VEC4",
            "sparse": {"count": 4, "indices": {"bufferView": idx, "componentType": 5121}, "values": {"bufferView": vals}}}));
        json!({"COLOR_0": g.accessors.len() - 1})
    } else {
        json!({})
    };
    let q = g.quad(1.0, 1.0, 5123, extra, white);
    g.node(json!({"mesh": q, "translation": [COLORS_AT[0], 0.0, COLORS_AT[1]]}));
    // Emissive (1, 0.5, 0) x strength 4, on a black surface.
    let mut em = json!({"pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0}});
    if on.emissive {
        em["emissiveFactor"] = json!([1.0, 0.5, 0.0]);
        em["extensions"] = json!({"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}});
    }
    let m = g.material(em);
    let q = g.quad(1.0, 1.0, 5123, json!({}), m);
    g.node(json!({"mesh": q, "translation": [EMISSIVE_AT[0], 0.0, EMISSIVE_AT[1]]}));
    // Alpha MASK: the left texel's alpha is 0, the right's 1; white otherwise.
    let half = g.texture([255, 255, 255, 0], [255, 255, 255, 255]);
    let mut mm = json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": half}, "metallicFactor": 0.0}});
    if on.mask {
        mm["alphaMode"] = json!("MASK");
    }
    let m = g.material(mm);
    let q = g.quad(1.0, 1.0, 5123, json!({}), m);
    g.node(json!({"mesh": q, "translation": [MASK_AT[0], 0.0, MASK_AT[1]]}));
    // A directional light from above, and perhaps a spot straight down at SPOT_AT.
    g.lights
        .push(json!({"type": "directional", "intensity": 2.0}));
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let down = [-h, 0.0, 0.0, h]; // −90° about X: −Z becomes −Y
    g.node(json!({"extensions": {"KHR_lights_punctual": {"light": 0}}, "rotation": down}));
    if let Some(range) = on.spot_range {
        let mut spot = json!({"type": "spot", "intensity": 20.0, "spot": {"innerConeAngle": 0.3, "outerConeAngle": 0.6}});
        if range > 0.0 {
            spot["range"] = json!(range);
        }
        g.lights.push(spot);
        g.node(json!({"extensions": {"KHR_lights_punctual": {"light": 1}}, "rotation": down, "translation": [SPOT_AT[0], SPOT_HEIGHT, SPOT_AT[1]]}));
    }
    // The orthographic camera 5 above the origin, looking down (screen up = −Z).
    g.node(json!({"camera": 0, "rotation": down, "translation": [0.0, 5.0, 0.0]}));
    g.bytes()
}

const SIZE: u32 = 240;

/// The pixel that sees world (x, z): the camera's view is 6 units wide, centred at the origin.
fn pixel([x, z]: [f32; 2]) -> (u32, u32) {
    let f = |v: f32| (((v / 3.0 + 1.0) / 2.0) * SIZE as f32) as u32;
    (f(x), f(z))
}

fn render(on: On) -> pbr_gl::Frame {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("features.glb");
    std::fs::write(&path, scene_glb(on)).unwrap();
    // The paper's look: the file's light alone, so that the amounts below are exact.
    let mut scene = pbr_gl::Scene::from_gltf_with(&path, None, pbr_gl::scene::Look::Paper)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        scene.camera.ortho_half_height.is_some(),
        "the file's orthographic camera"
    );
    scene.render.width = SIZE;
    scene.render.height = SIZE;
    let frame = renderer().render(&scene, 0.0).unwrap();
    assert_finite("features.glb", &frame.luminance);
    frame
}

fn lum(f: &pbr_gl::Frame, at: [f32; 2]) -> [f32; 3] {
    let (x, y) = pixel(at);
    let p = f.luminance.get_pixel(x, y);
    [p[0], p[1], p[2]]
}

#[test]
fn each_gltf_feature_changes_the_pixel_it_must() {
    let off = render(On::default());
    let on = render(On {
        transform: true,
        mirror: true,
        colors: true,
        emissive: true,
        mask: true,
        spot_range: None,
    });
    // Texture transform: red without, green with.
    let (a, b) = (lum(&off, TRANSFORM_AT), lum(&on, TRANSFORM_AT));
    assert!(
        a[0] > 4.0 * a[1] && b[1] > 4.0 * b[0],
        "texture transform: {a:?} → {b:?}"
    );
    // Mirrored node: lit exactly as unmirrored (a single-sided quad whose winding flipped
    // would be culled, showing the darker floor).
    let (a, b) = (lum(&off, MIRROR_AT), lum(&on, MIRROR_AT));
    assert!(
        (0..3).all(|k| (a[k] - b[k]).abs() <= 1e-3 * a[k].max(1e-3)),
        "mirror: {a:?} vs {b:?}"
    );
    let floor = lum(&off, [-1.0, -1.0]);
    assert!(
        a[1] > 1.5 * floor[1],
        "the white quad {a:?} is brighter than the floor {floor:?}"
    );
    // Vertex colours (a sparse accessor): white → (0.1, 0.2, 1.0) times the same light.
    let (a, b) = (lum(&off, COLORS_AT), lum(&on, COLORS_AT));
    for (k, c) in [0.1f32, 0.2, 1.0].iter().enumerate() {
        assert!(
            (b[k] / a[k] - c).abs() < 0.02,
            "vertex colour channel {k}: {a:?} → {b:?}"
        );
    }
    // Emissive: exactly (1, 0.5, 0) × 4 added, unshadowed.
    let (a, b) = (lum(&off, EMISSIVE_AT), lum(&on, EMISSIVE_AT));
    for (k, e) in [4.0f32, 2.0, 0.0].iter().enumerate() {
        assert!(
            (b[k] - a[k] - e).abs() < 1e-3,
            "emissive channel {k}: {a:?} → {b:?}"
        );
    }
    // MASK: the left half (alpha 0) is cut away, showing the floor; the right half stays.
    let left = [MASK_AT[0] - 0.25, MASK_AT[1]];
    let right = [MASK_AT[0] + 0.25, MASK_AT[1]];
    let floor = lum(&off, [MASK_AT[0], MASK_AT[1] + 1.0]);
    let (a, b) = (lum(&off, left), lum(&on, left));
    assert!(
        a[1] > 1.5 * floor[1],
        "opaque: the quad's left half shows ({a:?}, floor {floor:?})"
    );
    assert!(
        (b[1] - floor[1]).abs() < 0.02 * floor[1],
        "masked: the floor shows through ({b:?}, floor {floor:?})"
    );
    let (a, b) = (lum(&off, right), lum(&on, right));
    assert!(
        (a[1] - b[1]).abs() < 1e-3 * a[1],
        "masked: the right half stays ({a:?} → {b:?})"
    );
}

/// KHR_lights_punctual range: glTF's window (1 − (d/range)⁴)², computed here, on the spot's
/// light at the floor straight below it (d = 1.5 + 0.02); a range shorter than d leaves no
/// light at all.
/// KHR_texture_transform's rotation: +90° turns the coordinates counter-clockwise in glTF's
/// v-down uv space, u' = cos·u + sin·v = v (three.js, Babylon.js, Blender, the Sample Viewer).
/// A red | green texture, clamped: the split, vertical without rotation, becomes horizontal —
/// red where v < 0.5 (world z < 0 on this quad), green where v > 0.5. The README's transposed
/// matrix gives u' = −v instead, clamped to red everywhere.
#[test]
fn texture_transform_rotation_turns_the_way_the_viewers_do() {
    let mut g = Glb::default();
    let rg = g.texture([255, 0, 0, 255], [0, 255, 0, 255]);
    let info = json!({"index": rg, "extensions": {"KHR_texture_transform": {"rotation": std::f64::consts::FRAC_PI_2}}});
    let m = g.material(
        json!({"pbrMetallicRoughness": {"baseColorTexture": info, "metallicFactor": 0.0}}),
    );
    let q = g.quad(4.0, 1.0, 5123, json!({}), m);
    g.node(json!({"mesh": q}));
    g.sun_and_camera_above();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rotated.glb");
    std::fs::write(&path, g.bytes()).unwrap();
    let mut scene = pbr_gl::Scene::from_gltf_with(&path, None, pbr_gl::scene::Look::Paper)
        .unwrap_or_else(|e| panic!("{e}"));
    scene.render.width = SIZE;
    scene.render.height = SIZE;
    let frame = renderer().render(&scene, 0.0).unwrap();
    for (at, red) in [
        ([-1.0, -1.0], true),
        ([1.0, -1.0], true),
        ([-1.0, 1.0], false),
        ([1.0, 1.0], false),
    ] {
        let c = lum(&frame, at);
        let (want, other) = if red { (c[0], c[1]) } else { (c[1], c[0]) };
        assert!(
            want > 0.1 && want > 10.0 * other,
            "at world (x, z) {at:?}: {c:?}, expected {}",
            if red { "red" } else { "green" }
        );
    }
}

#[test]
fn a_spot_lights_range_windows_its_light_as_gltf_says() {
    let none = render(On::default());
    let unbounded = render(On {
        spot_range: Some(0.0),
        ..On::default()
    });
    let short = render(On {
        spot_range: Some(1.0),
        ..On::default()
    });
    let three = render(On {
        spot_range: Some(3.0),
        ..On::default()
    });
    let base = lum(&none, SPOT_AT)[1];
    let full = lum(&unbounded, SPOT_AT)[1] - base;
    assert!(
        full > 0.1 * base,
        "the spot lights the floor: {full} over {base}"
    );
    let cut = lum(&short, SPOT_AT)[1] - base;
    assert!(
        cut.abs() < 1e-4 * base,
        "range 1 < distance: no light, got {cut}"
    );
    let d = (SPOT_HEIGHT + 0.02) as f64;
    let want = (1.0 - (d / 3.0).powi(4)).powi(2);
    let got = ((lum(&three, SPOT_AT)[1] - base) / full) as f64;
    assert!(
        (got - want).abs() < 0.01,
        "range 3: {got:.4} of the light, glTF says {want:.4}"
    );
}

/// A valid glTF (a triangle; buffer as a data URI) and its JSON, to break in one place.
fn triangle_json() -> Value {
    use base64::Engine;
    let p: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let mut bin: Vec<u8> = bytemuck::cast_slice(&p).to_vec();
    bin.extend([0u16, 1, 2].iter().flat_map(|i| i.to_le_bytes()));
    bin.extend([0u8; 2]);
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
        "buffers": [{"byteLength": 44, "uri": uri}]
    })
}

fn run_binary(input: &Path, out: &Path) -> (bool, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_pbr-gl"))
        .args([
            "render",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--width",
            "32",
            "--height",
            "32",
        ])
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn malformed_gltf_files_fail_through_the_binary_naming_the_json_pointer() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    // The valid one renders.
    let good = dir.path().join("good.gltf");
    std::fs::write(&good, serde_json::to_vec(&triangle_json()).unwrap()).unwrap();
    let (ok, err) = run_binary(&good, &out);
    assert!(ok && out.exists(), "the valid triangle renders: {err}");
    std::fs::remove_file(&out).unwrap();

    type Edit = Box<dyn Fn(&mut Value)>;
    let edits: Vec<(&str, Edit, &str)> = vec![
        (
            "out-of-range accessor",
            Box::new(|j| j["accessors"][0]["count"] = json!(300)),
            "/meshes/0/primitives/0/attributes/POSITION",
        ),
        (
            "wrong component type",
            Box::new(|j| j["accessors"][0]["componentType"] = json!(5125)),
            "/meshes/0/primitives/0/attributes/POSITION",
        ),
        (
            "data URI not base64",
            Box::new(|j| {
                j["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,@@@@")
            }),
            "/buffers/0",
        ),
        (
            "missing buffer file",
            Box::new(|j| j["buffers"][0]["uri"] = json!("missing.bin")),
            "/buffers/0",
        ),
        (
            "missing image",
            Box::new(|j| {
                j["images"] = json!([{"uri": "missing.png"}]);
                j["textures"] = json!([{"source": 0}]);
                j["materials"] =
                    json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
                j["meshes"][0]["primitives"][0]["material"] = json!(0);
            }),
            "/images/0",
        ),
        (
            "attribute index out of range",
            Box::new(|j| j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(9)),
            "/meshes/0/primitives/0/attributes/POSITION",
        ),
        (
            "unsupported required extension",
            Box::new(|j| {
                j["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
                j["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
            }),
            "/extensionsRequired/0",
        ),
        (
            "schema break",
            Box::new(|j| j["meshes"][0]["primitives"][0]["mode"] = json!(99)),
            "/meshes/0/primitives/0/mode",
        ),
    ];
    for (what, edit, pointer) in &edits {
        let mut j = triangle_json();
        edit(&mut j);
        let path = dir.path().join("bad.gltf");
        std::fs::write(&path, serde_json::to_vec(&j).unwrap()).unwrap();
        let (ok, err) = run_binary(&path, &out);
        assert!(!ok, "{what}: must fail");
        assert!(!out.exists(), "{what}: no output file");
        assert!(
            err.contains("bad.gltf") && err.contains(pointer),
            "{what}: the message names the file and {pointer:?}:\n{err}"
        );
        assert!(!err.contains("panicked"), "{what}: a panic:\n{err}");
    }
    // An index beyond the vertices: POSITION cut to two vertices, index 2 stays.
    let bin_bad = dir.path().join("bad.gltf");
    let mut k = triangle_json();
    k["accessors"][0]["count"] = json!(2);
    std::fs::write(&bin_bad, serde_json::to_vec(&k).unwrap()).unwrap();
    let (ok, err) = run_binary(&bin_bad, &out);
    assert!(
        !ok && err.contains("/meshes/0/primitives/0/indices") && err.contains("beyond"),
        "index beyond vertices:\n{err}"
    );

    // Bad JSON and broken .glb containers.
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "bad.gltf",
            b"{\"asset\": {\"version\": \"2.0\"".to_vec(),
            "not valid glTF JSON",
        ),
        (
            "bad.glb",
            b"glTF\x02\x00\x00\x00\x08\x00\x00\x00".to_vec(),
            "length",
        ),
        (
            "bad.glb",
            {
                let mut b = b"glTF\x02\x00\x00\x00".to_vec();
                b.extend(40u32.to_le_bytes());
                b.extend(1000u32.to_le_bytes());
                b.extend(b"JSON");
                b.extend([b' '; 20]);
                b
            },
            "chunk",
        ),
        (
            "bad.glb",
            b"glTF\x01\x00\x00\x00\x0c\x00\x00\x00".to_vec(),
            "version 1",
        ),
    ];
    for (name, bytes, says) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let (ok, err) = run_binary(&path, &out);
        assert!(!ok && !out.exists(), "{name}: must fail without output");
        assert!(
            err.contains(name) && err.contains(says),
            "{name}: the message says {says:?}:\n{err}"
        );
        assert!(!err.contains("panicked"), "{name}: a panic:\n{err}");
    }
}

/// Hostile input, round 3: each class of glTF that used to hang, overflow, render blank or
/// be clamped silently is refused when loaded, naming the file and the JSON pointer of the
/// culprit; the node graph is checked before it is walked (a 3 KB file of nodes that each
/// list the same child twice made an exponential walk).
#[test]
fn round_three_gltf_input_is_refused_at_its_pointer() {
    let dir = tempfile::tempdir().unwrap();
    type Edit = Box<dyn Fn(&mut Value)>;
    let light = |j: &mut Value, l: Value| {
        j["extensionsUsed"] = json!(["KHR_lights_punctual"]);
        j["extensions"] = json!({"KHR_lights_punctual": {"lights": [l]}});
        j["nodes"] = json!([{"mesh": 0}, {"extensions": {"KHR_lights_punctual": {"light": 0}}}]);
        j["scenes"] = json!([{"nodes": [0, 1]}]);
    };
    let camera = |j: &mut Value, c: Value| {
        j["cameras"] = json!([c]);
        j["nodes"] = json!([{"mesh": 0}, {"camera": 0, "translation": [0.0, 0.0, 3.0]}]);
        j["scenes"] = json!([{"nodes": [0, 1]}]);
    };
    let factor = |key: &'static str, v: Value| -> Edit {
        Box::new(move |j: &mut Value| {
            j["materials"] = json!([{"pbrMetallicRoughness": {key: v.clone()}}]);
            j["meshes"][0]["primitives"][0]["material"] = json!(0);
        })
    };
    let edits: Vec<(&str, Edit, &str)> = vec![
        (
            "a child listed twice",
            Box::new(|j| {
                j["nodes"] = json!([{"children": [1, 1]}, {"mesh": 0}]);
            }),
            "/nodes/0/children/1",
        ),
        (
            "an exponential graph: 40 nodes each listing the next twice",
            Box::new(|j| {
                let mut nodes: Vec<Value> = (0..40)
                    .map(|i| json!({"children": [i + 1, i + 1]}))
                    .collect();
                nodes.push(json!({"mesh": 0}));
                j["nodes"] = json!(nodes);
            }),
            "/nodes/0/children/1",
        ),
        (
            "a node with two parents",
            Box::new(|j| {
                j["nodes"] = json!([{"children": [2]}, {"children": [2]}, {"mesh": 0}]);
                j["scenes"] = json!([{"nodes": [0, 1]}]);
            }),
            "/nodes/1/children/0",
        ),
        (
            "a cycle",
            Box::new(|j| {
                j["nodes"] = json!([{"children": [1], "mesh": 0}, {"children": [0]}]);
            }),
            "/nodes/0/children",
        ),
        (
            "a scene listing a child",
            Box::new(|j| {
                j["nodes"] = json!([{"children": [1]}, {"mesh": 0}]);
                j["scenes"] = json!([{"nodes": [0, 1]}]);
            }),
            "/scenes/0/nodes/1",
        ),
        (
            "more objects than a scene holds: 70000 nodes placing one mesh",
            Box::new(|j| {
                j["nodes"] = json!(vec![json!({"mesh": 0}); 70_000]);
                j["scenes"] = json!([{"nodes": (0..70_000).collect::<Vec<_>>()}]);
            }),
            "/meshes/0",
        ),
        (
            "glTF 1.0",
            Box::new(|j| j["asset"]["version"] = json!("1.0")),
            "/asset/version",
        ),
        (
            "matrix with TRS",
            Box::new(|j| {
                j["nodes"][0]["matrix"] = json!([
                    1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0
                ]);
                j["nodes"][0]["translation"] = json!([1.0, 0.0, 0.0]);
            }),
            "/nodes/0/matrix",
        ),
        (
            "a misaligned accessor",
            Box::new(|j| j["accessors"][1]["byteOffset"] = json!(1)),
            "/accessors/1/byteOffset",
        ),
        (
            "baseColorFactor 1e39",
            factor("baseColorFactor", json!([1e39, 0.5, 0.5, 1.0])),
            "/materials/0/pbrMetallicRoughness/baseColorFactor",
        ),
        (
            "baseColorFactor −1",
            factor("baseColorFactor", json!([-1.0, 0.5, 0.5, 1.0])),
            "/materials/0/pbrMetallicRoughness/baseColorFactor",
        ),
        (
            "metallicFactor 5",
            factor("metallicFactor", json!(5.0)),
            "/materials/0/pbrMetallicRoughness/metallicFactor",
        ),
        (
            "roughnessFactor −3",
            factor("roughnessFactor", json!(-3.0)),
            "/materials/0/pbrMetallicRoughness/roughnessFactor",
        ),
        (
            "emissiveStrength −50",
            Box::new(|j| {
                j["extensionsUsed"] = json!(["KHR_materials_emissive_strength"]);
                j["materials"] = json!([{"emissiveFactor": [1.0, 1.0, 1.0], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": -50.0}}}]);
                j["meshes"][0]["primitives"][0]["material"] = json!(0);
            }),
            "/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength",
        ),
        (
            "alphaCutoff −1",
            Box::new(|j| {
                j["materials"] = json!([{"alphaMode": "MASK", "alphaCutoff": -1.0}]);
                j["meshes"][0]["primitives"][0]["material"] = json!(0);
            }),
            "/materials/0/alphaCutoff",
        ),
        (
            "a texture-transform offset of 3e38",
            Box::new(|j| {
                j["extensionsUsed"] = json!(["KHR_texture_transform"]);
                j["images"] = json!([{"uri": "missing.png"}]);
                j["textures"] = json!([{"source": 0}]);
                j["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"offset": [3e38, 0.0]}}}}}]);
                j["meshes"][0]["primitives"][0]["material"] = json!(0);
            }),
            "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform",
        ),
        (
            "a light of intensity −10",
            Box::new(move |j| light(j, json!({"type": "point", "intensity": -10.0}))),
            "/extensions/KHR_lights_punctual/lights/0/intensity",
        ),
        (
            "a light colour of 5",
            Box::new(move |j| light(j, json!({"type": "point", "color": [5.0, 1.0, 1.0]}))),
            "/extensions/KHR_lights_punctual/lights/0/color",
        ),
        (
            "a spot's inner cone past its outer",
            Box::new(move |j| {
                light(
                    j,
                    json!({"type": "spot", "spot": {"innerConeAngle": 0.7, "outerConeAngle": 0.5}}),
                )
            }),
            "/extensions/KHR_lights_punctual/lights/0/spot/innerConeAngle",
        ),
        (
            "zfar < znear",
            Box::new(move |j| {
                camera(
                    j,
                    json!({"type": "perspective", "perspective": {"yfov": 0.8, "znear": 1.0, "zfar": 0.5}}),
                )
            }),
            "/cameras/0/perspective/zfar",
        ),
        (
            "yfov 0",
            Box::new(move |j| {
                camera(
                    j,
                    json!({"type": "perspective", "perspective": {"yfov": 0.0, "znear": 0.1}}),
                )
            }),
            "/cameras/0/perspective/yfov",
        ),
        (
            "xmag 0",
            Box::new(move |j| {
                camera(
                    j,
                    json!({"type": "orthographic", "orthographic": {"xmag": 0.0, "ymag": 1.0, "znear": 0.1, "zfar": 10.0}}),
                )
            }),
            "/cameras/0/orthographic/xmag",
        ),
    ];
    for (what, edit, pointer) in &edits {
        let mut j = triangle_json();
        edit(&mut j);
        let path = dir.path().join("bad.gltf");
        std::fs::write(&path, serde_json::to_vec(&j).unwrap()).unwrap();
        let start = std::time::Instant::now();
        let err = match pbr_gl::Scene::load(&path) {
            Ok(_) => panic!("{what}: must be refused"),
            Err(e) => e.to_string(),
        };
        assert!(
            err.contains("bad.gltf") && err.contains(pointer),
            "{what}: the message names the file and {pointer:?}:\n{err}"
        );
        assert!(
            start.elapsed().as_secs() < 5,
            "{what}: took {:?}",
            start.elapsed()
        );
    }
    // Through the binary: exit status, no output, and the extension spelt as the JSON does.
    let out = dir.path().join("out.png");
    let mut j = triangle_json();
    light(&mut j, json!({"type": "point", "intensity": -10.0}));
    let path = dir.path().join("bad.gltf");
    std::fs::write(&path, serde_json::to_vec(&j).unwrap()).unwrap();
    let (ok, err) = run_binary(&path, &out);
    assert!(
        !ok && !out.exists() && err.contains("KHR_lights_punctual"),
        "{err}"
    );
}

/// A buffer or image URI that leaves the glTF file's folder (`../`, `%2e%2e/`, an absolute
/// path) is refused, naming the pointer and the opt-in; `--allow-outside-uris` reads it.
#[test]
fn uris_outside_the_models_folder_need_an_opt_in() {
    use base64::Engine;
    let dir = tempfile::tempdir().unwrap();
    let model_dir = dir.path().join("model");
    std::fs::create_dir(&model_dir).unwrap();
    // The triangle's buffer, as a file one folder up.
    let good = triangle_json();
    let uri = good["buffers"][0]["uri"].as_str().unwrap();
    let data = base64::engine::general_purpose::STANDARD
        .decode(uri.split_once(',').unwrap().1)
        .unwrap();
    std::fs::write(dir.path().join("secret.bin"), &data).unwrap();
    let out = dir.path().join("out.png");
    for uri in [
        "../secret.bin".to_string(),
        "%2e%2e/secret.bin".to_string(),
        dir.path().join("secret.bin").display().to_string(),
    ] {
        let mut j = triangle_json();
        j["buffers"][0]["uri"] = json!(uri);
        let path = model_dir.join("outside.gltf");
        std::fs::write(&path, serde_json::to_vec(&j).unwrap()).unwrap();
        let (ok, err) = run_binary(&path, &out);
        assert!(!ok && !out.exists(), "{uri}: must be refused");
        assert!(
            err.contains("/buffers/0") && err.contains("--allow-outside-uris"),
            "{uri}:\n{err}"
        );
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_pbr-gl"))
            .args([
                "render",
                path.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ])
            .args(["--width", "16", "--height", "16", "--allow-outside-uris"])
            .output()
            .unwrap();
        assert!(
            o.status.success() && out.exists(),
            "{uri} with the opt-in: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        std::fs::remove_file(&out).unwrap();
    }
}

/// A valid camera with znear 1e-7 and no zfar (glTF's infinite projection) sees the scene: the
/// far plane goes past it and znear is raised to keep the depth buffer's precision, with a
/// warning, instead of a far plane of 1e-1 m and a blank image.
#[test]
fn an_infinite_camera_with_a_tiny_znear_sees_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let mut j = triangle_json();
    j["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 1e-7}}]);
    j["nodes"] = json!([{"mesh": 0}, {"camera": 0, "translation": [0.3, 0.3, 3.0]}]);
    j["scenes"] = json!([{"nodes": [0, 1]}]);
    j["materials"] = json!([{"doubleSided": true}]);
    j["meshes"][0]["primitives"][0]["material"] = json!(0);
    let path = dir.path().join("far.gltf");
    std::fs::write(&path, serde_json::to_vec(&j).unwrap()).unwrap();
    let mut scene = pbr_gl::Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        scene.camera.far > 3.0 && scene.camera.far.is_finite(),
        "far {}",
        scene.camera.far
    );
    assert!(
        scene.camera.near >= scene.camera.far * 1e-6,
        "near {}",
        scene.camera.near
    );
    scene.render.width = 64;
    scene.render.height = 64;
    scene.render.aa = pbr_gl::scene::Antialiasing::None;
    let mut r = renderer();
    r.render(&scene, 0.0).unwrap();
    let (_, layer_b) = r.renderer().read_gbuffer();
    // The triangle faces +Z: its normal's z is layer b's second channel.
    let covered = layer_b.pixels().filter(|p| p[1] > 0.5).count();
    assert!(covered > 100, "the triangle covers {covered} pixels");
}

/// 300 primitives (real glTF scenes have hundreds; the paper's stencil tags tell 255 apart):
/// every quad renders in its own colour, drawn through the material-layer G-buffer.
#[test]
fn three_hundred_primitives_each_keep_their_material() {
    let mut g = Glb::default();
    let (nx, nz) = (20usize, 15usize);
    let colour = |i: usize| {
        [
            0.1 + 0.8 * i as f32 / 299.0,
            0.9 - 0.8 * i as f32 / 299.0,
            0.3,
        ]
    };
    for i in 0..nx * nz {
        let m = g.material(json!({"pbrMetallicRoughness": {"baseColorFactor": [colour(i)[0], colour(i)[1], colour(i)[2], 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.5}}));
        let q = g.quad(0.25, 1.0, 5123, json!({}), m);
        let (x, z) = (-2.85 + 0.3 * (i % nx) as f32, -2.1 + 0.3 * (i / nx) as f32);
        g.node(json!({"mesh": q, "translation": [x, 0.0, z]}));
    }
    g.sun_and_camera_above();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("many.glb");
    std::fs::write(&path, g.bytes()).unwrap();
    let mut scene = pbr_gl::Scene::from_gltf_with(&path, None, pbr_gl::scene::Look::Paper).unwrap();
    assert_eq!(scene.objects.len(), 300);
    scene.render.width = SIZE;
    scene.render.height = SIZE;
    scene.render.ambient = glam::Vec3::ZERO;
    let frame = renderer().render(&scene, 0.0).unwrap();
    for i in [0, 1, 150, 254, 255, 256, 299] {
        let (x, z) = (-2.85 + 0.3 * (i % nx) as f32, -2.1 + 0.3 * (i / nx) as f32);
        let l = lum(&frame, [x, z]);
        let c = colour(i);
        // Metal lit and seen from straight above (h = n, so Fresnel is F0 = albedo), the same
        // light on every quad: the red/green ratio is the albedo's.
        let (got, want) = (l[0] / l[1], c[0] / c[1]);
        assert!(
            (got / want - 1.0).abs() < 0.02,
            "quad {i}: red/green {got:.4}, its albedo's {want:.4} ({l:?})"
        );
    }
}

/// KHR_mesh_quantization (SHORT positions, scaled by the node), a mesh of two primitives with
/// their own materials, instancing (one mesh, two nodes, uploaded once), a JPEG texture, and a
/// scene file's `node = "Name"` picking one node.
#[test]
fn quantized_instanced_two_primitive_mesh_with_a_jpeg_and_node_selection() {
    let mut g = Glb::default();
    let red = g.material(json!({"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.05, 0.05, 1.0], "metallicFactor": 0.0}}));
    let jpeg = {
        let img = image::RgbImage::from_pixel(8, 8, image::Rgb([20, 220, 30]));
        let mut bytes = Vec::new();
        img.write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Jpeg,
        )
        .unwrap();
        bytes
    };
    let view = g.view(&jpeg);
    g.images
        .push(json!({"bufferView": view, "mimeType": "image/jpeg"}));
    g.samplers.push(json!({}));
    g.textures.push(json!({"source": 0, "sampler": 0}));
    let green = g.material(
        json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0}}),
    );
    // Primitive A: SHORT positions (±50, the node scales by 0.01), float normals.
    let corners: [[i16; 3]; 4] = [[-50, 0, 50], [50, 0, 50], [50, 0, -50], [-50, 0, -50]];
    let bytes: Vec<u8> = corners
        .iter()
        .flat_map(|c| c.iter().flat_map(|v| v.to_le_bytes()).chain([0, 0]))
        .collect();
    let pv = g.view(&bytes);
    g.views[pv]["byteStride"] = json!(8);
    g.accessors.push(json!({"bufferView": pv, "componentType": 5122, "count": 4, "type": "VEC3", "min": [-50, 0, -50], "max": [50, 0, 50]}));
    let pos_a = g.accessors.len() - 1;
    let normals: Vec<f32> = (0..4).flat_map(|_| [0.0, 1.0, 0.0]).collect();
    let nrm = g.floats(&normals, "VEC3", false);
    let idx = g.view(&[0u8, 1, 2, 0, 2, 3]);
    g.accessors
        .push(json!({"bufferView": idx, "componentType": 5121, "count": 6, "type": "SCALAR"}));
    let idx_a = g.accessors.len() - 1;
    // Primitive B: floats, 110 units (1.1 after scaling) along +X, with uvs for the JPEG.
    let pb: Vec<f32> = [[-50.0, 50.0], [50.0, 50.0], [50.0, -50.0], [-50.0, -50.0]]
        .iter()
        .flat_map(|[x, z]| [x + 110.0, 0.0, *z])
        .collect();
    let pos_b = g.floats(&pb, "VEC3", true);
    let uv = g.floats(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0], "VEC2", false);
    g.meshes.push(json!({"primitives": [
        {"attributes": {"POSITION": pos_a, "NORMAL": nrm}, "indices": idx_a, "material": red},
        {"attributes": {"POSITION": pos_b, "NORMAL": nrm, "TEXCOORD_0": uv}, "indices": idx_a, "material": green},
    ]}));
    let mesh = g.meshes.len() - 1;
    g.node(json!({"name": "left", "mesh": mesh, "translation": [-1.0, 0.0, -1.5], "scale": [0.01, 0.01, 0.01]}));
    g.node(json!({"name": "right", "mesh": mesh, "translation": [-1.0, 0.0, 1.5], "scale": [0.01, 0.01, 0.01]}));
    g.sun_and_camera_above();
    let mut bytes = g.bytes();
    // Declare the quantization as required, as such files do (the JSON chunk is padded).
    let text = String::from_utf8_lossy(&bytes[20..]).into_owned();
    assert!(text.contains("\"extensionsUsed\":["));
    let patched = text.replacen("\"extensionsUsed\":[", "\"extensionsRequired\":[\"KHR_mesh_quantization\"],\"extensionsUsed\":[\"KHR_mesh_quantization\",", 1);
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json: String = patched
        .chars()
        .take(json_len + patched.len() - text.len())
        .collect();
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let bin = bytes[20 + json_len..].to_vec();
    bytes = b"glTF".to_vec();
    bytes.extend(2u32.to_le_bytes());
    bytes.extend(((12 + 8 + json.len() + bin.len()) as u32).to_le_bytes());
    bytes.extend((json.len() as u32).to_le_bytes());
    bytes.extend(b"JSON");
    bytes.extend(&json);
    bytes.extend(&bin);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("parts.glb");
    std::fs::write(&path, &bytes).unwrap();
    let mut scene = pbr_gl::Scene::from_gltf_with(&path, None, pbr_gl::scene::Look::Paper)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.objects.len(), 4, "2 nodes x 2 primitives");
    assert!(
        std::sync::Arc::ptr_eq(&scene.objects[0].mesh, &scene.objects[2].mesh),
        "instanced: one mesh"
    );
    scene.render.width = SIZE;
    scene.render.height = SIZE;
    let frame = renderer().render(&scene, 0.0).unwrap();
    for z in [-1.5, 1.5] {
        let a = lum(&frame, [-1.0, z]);
        let b = lum(&frame, [0.1, z]);
        assert!(
            a[0] > 5.0 * a[1],
            "primitive A (quantized, red) at z {z}: {a:?}"
        );
        assert!(
            b[1] > 3.0 * b[0],
            "primitive B (JPEG, green) at z {z}: {b:?}"
        );
    }
    let toml = format!(
        "[[object]]\ngltf = {:?}\nnode = \"right\"\n",
        path.display().to_string()
    );
    let one = pbr_gl::Scene::from_toml(&toml, "node.toml", ".").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        one.objects.len(),
        2,
        "node = \"right\": its two primitives only"
    );
    let bad = format!(
        "[[object]]\ngltf = {:?}\nnode = \"middle\"\n",
        path.display().to_string()
    );
    let e = pbr_gl::Scene::from_toml(&bad, "node.toml", ".")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("node.toml:2") && e.contains("\"middle\"") && e.contains("right"),
        "{e}"
    );
}

/// occlusionTexture.strength and normalTexture.scale, applied on upload: lit by the ambient
/// term alone, a quad whose occlusion map is black shows 1 − strength of the ambient; a
/// normal map scaled to 0 is flat, so its quad is lit exactly as one without the map, and at
/// scale 1 it is not.
#[test]
fn occlusion_strength_and_normal_scale_do_what_gltf_says() {
    let mut g = Glb::default();
    let black = g.texture([0, 0, 0, 255], [0, 0, 0, 255]);
    // A tilted normal: (0.6, 0, 0.8) encoded.
    let tilted = g.texture([204, 128, 230, 255], [204, 128, 230, 255]);
    let at = [
        [-2.0, -2.0],
        [0.0, -2.0],
        [2.0, -2.0],
        [-2.0, 1.0],
        [0.0, 1.0],
        [2.0, 1.0],
    ];
    let materials = [
        json!({"pbrMetallicRoughness": {"metallicFactor": 0.0}}),
        json!({"pbrMetallicRoughness": {"metallicFactor": 0.0}, "occlusionTexture": {"index": black, "strength": 1.0}}),
        json!({"pbrMetallicRoughness": {"metallicFactor": 0.0}, "occlusionTexture": {"index": black, "strength": 0.5}}),
        json!({"pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 0.8}}),
        json!({"pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 0.8}, "normalTexture": {"index": tilted, "scale": 0.0}}),
        json!({"pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 0.8}, "normalTexture": {"index": tilted, "scale": 1.0}}),
    ];
    for (m, [x, z]) in materials.into_iter().zip(at) {
        let m = g.material(m);
        let q = g.quad(1.0, 1.0, 5123, json!({}), m);
        g.node(json!({"mesh": q, "translation": [x, 0.0, z]}));
    }
    let h = std::f64::consts::FRAC_1_SQRT_2;
    g.node(json!({"camera": 0, "rotation": [-h, 0.0, 0.0, h], "translation": [0.0, 5.0, 0.0]}));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("maps.glb");
    std::fs::write(&path, g.bytes()).unwrap();
    let mut scene = pbr_gl::Scene::from_gltf_with(&path, None, pbr_gl::scene::Look::Paper).unwrap();
    scene.render.width = SIZE;
    scene.render.height = SIZE;
    // Ambient only.
    scene.orbit = None;
    scene.lights.clear();
    scene.render.ambient = glam::Vec3::ONE;
    let ambient = renderer().render(&scene, 0.0).unwrap();
    let (open, closed, half) = (
        lum(&ambient, at[0])[1],
        lum(&ambient, at[1])[1],
        lum(&ambient, at[2])[1],
    );
    assert!(
        open > 0.1 && closed.abs() < 1e-6,
        "strength 1: occlusion 0 ({open} → {closed})"
    );
    // The strength is applied to the map's bytes (it stays 8-bit on the GPU): half a step.
    assert!(
        (half / open - 0.5).abs() <= 0.5 / 255.0 + 1e-4,
        "strength 0.5: half the ambient ({half} of {open})"
    );
    // One light at a slant: the tilted normal changes the shading; scale 0 does not.
    scene.render.ambient = glam::Vec3::ZERO;
    scene.lights.push(pbr_gl::Light::directional(
        glam::Vec3::new(-0.6, -0.8, 0.0),
        glam::Vec3::ONE,
        2.0,
    ));
    let lit = renderer().render(&scene, 0.0).unwrap();
    let (flat, zero, one) = (
        lum(&lit, at[3])[1],
        lum(&lit, at[4])[1],
        lum(&lit, at[5])[1],
    );
    assert!(
        (zero / flat - 1.0).abs() < 0.01,
        "scale 0 is flat: {zero} vs {flat}"
    );
    assert!(
        (one / flat - 1.0).abs() > 0.1,
        "scale 1 tilts the normal: {one} vs {flat}"
    );
}

/// Primitives whose materials use the same glTF image share its decoded pixels and its
/// texture: one decode and one upload however many use it (64 quads, each its own material,
/// all one base colour texture and one metallic-roughness texture).
#[test]
fn primitives_sharing_an_image_share_one_texture() {
    let mut g = Glb::default();
    let t = g.texture([200, 100, 50, 255], [50, 100, 200, 255]);
    for i in 0..64 {
        let m = g.material(json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": t}, "metallicRoughnessTexture": {"index": t}}}));
        let q = g.quad(0.3, 1.0, 5123, json!({}), m);
        g.node(json!({"mesh": q, "translation": [(i % 8) as f32 * 0.4 - 1.4, 0.0, (i / 8) as f32 * 0.4 - 1.4]}));
    }
    g.sun_and_camera_above();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("shared.glb");
    std::fs::write(&path, g.bytes()).unwrap();
    let scene = pbr_gl::Scene::from_gltf(&path, None).unwrap();
    assert_eq!(scene.objects.len(), 64);
    let first = &scene.objects[0].material;
    let pixels = |m: &pbr_gl::scene::Material| match &m.albedo {
        pbr_gl::scene::ColorMap::Image(i) => i.pixels.clone(),
        _ => panic!("an albedo image"),
    };
    for o in &scene.objects {
        assert!(
            std::sync::Arc::ptr_eq(&pixels(&o.material), &pixels(first)),
            "one decode"
        );
    }
    let mut r = renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let (a, m) = (&gpu.objects[0].albedo, &gpu.objects[0].metalness);
    for o in &gpu.objects {
        assert!(
            std::rc::Rc::ptr_eq(&o.albedo, a) && std::rc::Rc::ptr_eq(&o.metalness, m),
            "one upload"
        );
    }
    // Metalness and roughness come from one packed image but are two textures (two channels).
    assert!(!std::rc::Rc::ptr_eq(&gpu.objects[0].roughness, m));
}
