//! The TOML scene file: parsing with exact error positions, then loading what it names.
//! The format is documented in `docs/scene-format.md`.

use super::{
    hex_color, Camera, Channels, ColorMap, ImageData, Light, LightKind, Look, Material, MeshData,
    Object, OrbitRig, RenderSettings, ScalarMap, Scene, SpotRamp, Transform, MAX_OBJECTS, MAX_SIZE,
};
use crate::error::{Error, Result};
use glam::Vec3;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::collections::HashMap;
use std::fmt;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

use super::source::{DirSource, EmbeddedSource, Source};

pub(crate) fn load_path(path: &Path, look: Option<Look>) -> Result<Scene> {
    let bytes = crate::input::read_limited(path, crate::input::MAX_SCENE_BYTES, "a scene file")
        .map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
    let text = String::from_utf8(bytes).map_err(|e| Error::Scene {
        path: path.to_path_buf(),
        line: 0,
        column: 0,
        message: format!("is not UTF-8 text ({e}); save it as UTF-8"),
    })?;
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    load_text(&text, path, &DirSource(base), look)
}

pub(crate) fn load_embedded(
    files: &'static [(&'static str, &'static [u8])],
    look: Option<Look>,
) -> Result<Scene> {
    let src = EmbeddedSource(files);
    let bytes = src
        .read("scene.toml", 0, "")
        .map_err(|source| Error::Read {
            path: src.show("scene.toml"),
            source,
        })?;
    let text = String::from_utf8(bytes).expect("the built-in scene is UTF-8");
    load_text(&text, &src.show("scene.toml"), &src, look)
}

// ---------------------------------------------------------------------------------------------
// The file's shape. `deny_unknown_fields` everywhere: a typo is an error, never silently ignored.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    camera: Option<CameraFile>,
    render: Option<RenderFile>,
    #[serde(default)]
    object: Vec<ObjectFile>,
    #[serde(default)]
    light: Vec<LightFile>,
    lights: Option<LightsFile>,
    environment: Option<Spanned<EnvironmentFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentFile {
    map: Option<Spanned<String>>,
    generated: Option<Spanned<String>>,
    sun: Option<Spanned<Point>>,
    turbidity: Option<Spanned<f32>>,
    color: Option<Color>,
    intensity: Option<NonNegative>,
    rotation: Option<Finite>,
    background: Option<Spanned<String>>,
    keep_ambient: Option<bool>,
    specular_occlusion: Option<bool>,
    energy_compensation: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    orbit: Option<Spanned<OrbitFile>>,
    eye: Option<Spanned<Point>>,
    target: Option<Spanned<Point>>,
    fov_y: Option<Spanned<Positive>>,
    near: Option<Spanned<Positive>>,
    far: Option<Spanned<Positive>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OrbitFile {
    theta: Option<Finite>,
    phi: Option<Spanned<Finite>>,
    distance: Option<Positive>,
}

/// `[render]`: `look`, then any of the declared settings by key ([`super::settings::declared`]),
/// each value kept with its position for errors.
type RenderFile = std::collections::BTreeMap<Spanned<String>, Spanned<toml::Value>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectFile {
    name: Option<String>,
    mesh: Option<Spanned<String>>,
    gltf: Option<Spanned<String>>,
    node: Option<Spanned<String>>,
    albedo: Option<Spanned<MapValue>>,
    normal: Option<Spanned<String>>,
    metalness: Option<Spanned<MapValue>>,
    roughness: Option<Spanned<MapValue>>,
    occlusion: Option<Spanned<MapValue>>,
    phong: Option<PhongFile>,
    translate: Option<Point>,
    rotate: Option<Point>,
    scale: Option<ScaleValue>,
}

/// `phong = { diffuse = …, specular = …, shininess = … }`: an object's own Blinn-Phong
/// parameters (for `shading = "phong"`); each left out is converted from its maps.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PhongFile {
    diffuse: Option<Color>,
    specular: Option<Color>,
    shininess: Option<Spanned<NonNegative>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFile {
    kind: Option<Spanned<String>>,
    position: Option<Point>,
    direction: Option<Spanned<Point>>,
    inner: Option<Spanned<Finite>>,
    outer: Option<Spanned<Finite>>,
    color: Option<Color>,
    intensity: Option<NonNegative>,
    shadow: Option<bool>,
    shadow_map_size: Option<Size>,
    range: Option<Spanned<Positive>>,
    falloff: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightsFile {
    orbit: Option<OrbitRigFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OrbitRigFile {
    count: Option<LightCount>,
    radius: Option<Positive>,
    center: Option<Point>,
    color: Option<Color>,
    intensity: Option<NonNegative>,
    elevation: Option<Finite>,
    swing: Option<Finite>,
}

// ---------------------------------------------------------------------------------------------
// Values with their own rules. Each checks itself while deserializing, so toml reports the
// exact position of a bad value.

/// A linear colour: `[r, g, b]` floats or a hex string `"rrggbb"` read as bytes/255.
struct Color(Vec3);

impl<'de> Deserialize<'de> for Color {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Color;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a colour: [r, g, b] linear floats, or a hex string like \"e0bd91\"")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Color, E> {
                hex_color(s).map(Color).ok_or_else(|| {
                    E::custom(format!(
                        "{s:?} is not a hex colour: write six hex digits like \"e0bd91\", or [r, g, b]"
                    ))
                })
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Color, A::Error> {
                let c = rgb_from_seq(seq)?;
                if c.iter().any(|v| *v < 0.0 || !v.is_finite()) {
                    return Err(de::Error::custom(
                        "colour components must be finite and ≥ 0",
                    ));
                }
                Ok(Color(Vec3::from_array(c)))
            }
        }
        d.deserialize_any(V)
    }
}

fn rgb_from_seq<'de, A: SeqAccess<'de>>(mut seq: A) -> Result<[f32; 3], A::Error> {
    let mut c = [0.0f32; 3];
    for (i, slot) in c.iter_mut().enumerate() {
        *slot = seq
            .next_element::<f64>()?
            .ok_or_else(|| de::Error::invalid_length(i, &"three numbers [r, g, b]"))?
            as f32;
    }
    if seq.next_element::<f64>()?.is_some() {
        return Err(de::Error::invalid_length(4, &"three numbers [r, g, b]"));
    }
    Ok(c)
}

/// A map in the scene file: a path (string), a number, or `[r, g, b]`.
enum MapValue {
    Path(String),
    Number(f32),
    Rgb([f32; 3]),
}

impl<'de> Deserialize<'de> for MapValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = MapValue;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a path to a PNG file, a number, or [r, g, b]")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<MapValue, E> {
                Ok(MapValue::Path(s.to_string()))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<MapValue, E> {
                Ok(MapValue::Number(v as f32))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<MapValue, E> {
                Ok(MapValue::Number(v as f32))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<MapValue, A::Error> {
                rgb_from_seq(seq).map(MapValue::Rgb)
            }
        }
        d.deserialize_any(V)
    }
}

/// A finite number (TOML has `nan` and `inf`).
struct Finite(f32);

impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        if v.is_finite() && v.abs() <= f32::MAX as f64 {
            Ok(Finite(v as f32))
        } else {
            Err(de::Error::custom(format!(
                "must be a finite number, not {v}"
            )))
        }
    }
}

/// A finite number ≥ 0.
struct NonNegative(f32);

impl<'de> Deserialize<'de> for NonNegative {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Finite::deserialize(d)?.0;
        if v >= 0.0 {
            Ok(NonNegative(v))
        } else {
            Err(de::Error::custom(format!("must be ≥ 0, not {v}")))
        }
    }
}

/// `[x, y, z]`, finite.
struct Point([f32; 3]);

impl<'de> Deserialize<'de> for Point {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = <[f64; 3]>::deserialize(d)?;
        if v.iter().all(|c| c.is_finite() && c.abs() <= 1e30) {
            Ok(Point(v.map(|c| c as f32)))
        } else {
            Err(de::Error::custom(format!(
                "[{}, {}, {}]: every component must be a finite number",
                v[0], v[1], v[2]
            )))
        }
    }
}

impl Point {
    fn vec3(&self) -> Vec3 {
        Vec3::from_array(self.0)
    }
}

/// The number of lights of the orbiting rig, 0..=[`MAX_LIGHTS`](crate::scene::MAX_LIGHTS).
struct LightCount(u32);

impl<'de> Deserialize<'de> for LightCount {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = i64::deserialize(d)?;
        let max = crate::scene::MAX_LIGHTS as i64;
        if (0..=max).contains(&v) {
            Ok(LightCount(v as u32))
        } else {
            Err(de::Error::custom(format!(
                "must be a whole number of lights in 0..={max}, not {v}"
            )))
        }
    }
}

/// A number > 0.
struct Positive(f32);

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        if v > 0.0 && v.is_finite() {
            Ok(Positive(v as f32))
        } else {
            Err(de::Error::custom(format!("must be a number > 0, not {v}")))
        }
    }
}

/// A size in pixels, 1..=[`MAX_SIZE`].
struct Size(u32);

impl<'de> Deserialize<'de> for Size {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = i64::deserialize(d)?;
        if (1..=MAX_SIZE as i64).contains(&v) {
            Ok(Size(v as u32))
        } else {
            Err(de::Error::custom(format!(
                "must be a whole number of pixels in 1..={MAX_SIZE}, not {v}"
            )))
        }
    }
}

/// `scale`: one number, or `[x, y, z]`.
struct ScaleValue(Vec3);

impl<'de> Deserialize<'de> for ScaleValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ScaleValue;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or [x, y, z]")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScaleValue, E> {
                checked_scale(Vec3::splat(v as f32)).map_err(E::custom)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScaleValue, E> {
                self.visit_f64(v as f64)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<ScaleValue, A::Error> {
                checked_scale(Vec3::from_array(rgb_from_seq(seq)?)).map_err(de::Error::custom)
            }
        }
        d.deserialize_any(V)
    }
}

/// A scale must be finite and non-zero on every axis (a zero collapses the object; a negative
/// one mirrors it, which is allowed).
fn checked_scale(v: Vec3) -> Result<ScaleValue, String> {
    if v.is_finite() && v.abs().min_element() > 1e-12 && v.abs().max_element() < 1e30 {
        Ok(ScaleValue(v))
    } else {
        Err(format!(
            "scale {v}: give finite, non-zero numbers (negative mirrors the object)"
        ))
    }
}

// ---------------------------------------------------------------------------------------------

/// The key whose value starts at byte `at`, when `at` follows `key =` (or `key = [`) on its
/// line: for naming the key in a value's error.
fn key_before(text: &str, at: usize) -> Option<&str> {
    let at = at.min(text.len());
    if !text.is_char_boundary(at) {
        return None;
    }
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let before = &text[line_start..at];
    let eq = before.rfind('=')?;
    let key = before[..eq].trim_end();
    // The key: the trailing run of bare-key characters (all ASCII, so byte offsets are safe).
    let start = key
        .char_indices()
        .rev()
        .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-'))
        .map_or(0, |(i, c)| i + c.len_utf8());
    let key = &key[start..];
    (!key.is_empty()).then_some(key)
}

/// serde's words for types, as a scene file's author knows them: "expected i64" is "expected a
/// whole number", a "struct CameraFile" is a table, a "sequence" a list.
fn plain_words(message: &str) -> String {
    let mut m = message.to_string();
    // "expected struct OrbitFile with 3 elements" / "expected struct CameraFile"
    while let Some(at) = m.find("expected struct ") {
        let rest = &m[at + "expected struct ".len()..];
        let name_end = rest
            .find(|c: char| !c.is_ascii_alphanumeric())
            .unwrap_or(rest.len());
        let mut end = at + "expected struct ".len() + name_end;
        if let Some(tail) = m[end..].strip_prefix(" with ") {
            if let Some(e) = tail.find(" elements") {
                end += " with ".len() + e + " elements".len();
            }
        }
        m.replace_range(
            at..end,
            "expected a table (`{ key = value, … }` or a [section])",
        );
    }
    for (from, to) in [
        ("invalid type: ", "got "),
        ("invalid length ", "got a list of length "),
        ("floating point `", "the number `"),
        ("integer `", "the whole number `"),
        ("string \"", "the text \""),
        ("boolean `", "the boolean `"),
        (", expected i64", ", expected a whole number"),
        (", expected u32", ", expected a whole number"),
        (", expected u64", ", expected a whole number"),
        (", expected f64", ", expected a number"),
        (", expected f32", ", expected a number"),
        ("got map,", "got a table,"),
        ("got sequence,", "got a list,"),
        ("expected a sequence", "expected a list [ … ]"),
        ("expected a map", "expected a table"),
    ] {
        m = m.replace(from, to);
    }
    m
}

/// 1-based (line, column) of byte offset `at` in `text`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(at, |nl| at - nl - 1) + 1;
    (line, column)
}

struct Ctx<'a> {
    text: &'a str,
    name: &'a Path,
    src: &'a dyn Source,
    meshes: HashMap<String, Arc<MeshData>>,
    images: HashMap<(String, bool), ImageData>,
}

impl Ctx<'_> {
    /// An error about the whole file (no line: the message names no position).
    fn whole_file(&self, message: String) -> Error {
        Error::Scene {
            path: self.name.to_path_buf(),
            line: 0,
            column: 0,
            message,
        }
    }

    fn err_at(&self, span: std::ops::Range<usize>, message: impl Into<String>) -> Error {
        let (line, column) = line_col(self.text, span.start);
        Error::Scene {
            path: self.name.to_path_buf(),
            line,
            column,
            message: message.into(),
        }
    }

    fn read(&self, rel: &Spanned<String>, limit: u64, what: &str) -> Result<Vec<u8>> {
        self.src.read(rel.get_ref(), limit, what).map_err(|e| {
            self.err_at(
                rel.span(),
                format!(
                    "cannot read {}: {e}. Paths are relative to the scene file.",
                    self.src.show(rel.get_ref()).display()
                ),
            )
        })
    }

    fn mesh(&mut self, rel: &Spanned<String>) -> Result<Arc<MeshData>> {
        if let Some(m) = self.meshes.get(rel.get_ref()) {
            return Ok(m.clone());
        }
        let bytes = self.read(rel, super::MAX_OBJ_BYTES as u64, "an OBJ mesh")?;
        let mesh = MeshData::from_obj_bytes(self.src.show(rel.get_ref()), &bytes)
            .map_err(|e| self.err_at(rel.span(), e.to_string()))?;
        let mesh = Arc::new(mesh);
        self.meshes.insert(rel.get_ref().clone(), mesh.clone());
        Ok(mesh)
    }

    fn image(&mut self, rel: &Spanned<String>, channels: Channels) -> Result<ImageData> {
        let key = (rel.get_ref().clone(), channels == Channels::Rgb);
        if let Some(img) = self.images.get(&key) {
            return Ok(img.clone());
        }
        let bytes = self.read(rel, crate::input::MAX_IMAGE_FILE_BYTES, "an image")?;
        self.fits_budget(rel.get_ref(), &bytes, channels, &[])
            .map_err(|m| self.err_at(rel.span(), format!("the scene {m}")))?;
        let img = ImageData::decode(self.src.show(rel.get_ref()), &bytes, channels)
            .map_err(|e| self.err_at(rel.span(), e.to_string()))?;
        self.images.insert(key, img.clone());
        Ok(img)
    }

    /// Checks from the header of the map `rel`, before decoding (a small file may declare a huge
    /// image), that it fits the memory budget with the maps loaded so far and those `pending`;
    /// returns its cost, or `None` for a file with no header to read (the decoder says why).
    fn fits_budget(
        &self,
        rel: &str,
        bytes: &[u8],
        channels: Channels,
        pending: &[(String, u64)],
    ) -> std::result::Result<Option<u64>, String> {
        let Some((w, h, sixteen)) = ImageData::peek(bytes) else {
            return Ok(None);
        };
        let cost = super::budget::image_cost(w, h, channels == Channels::Rgb, sixteen);
        let mut loaded: Vec<(String, u64)> = self
            .images
            .values()
            .map(|i| (i.name.display().to_string(), super::budget::map_cost(i)))
            .collect();
        loaded.extend_from_slice(pending);
        let name = format!("{} ({w}x{h})", self.src.show(rel).display());
        super::budget::check(loaded, Some((name, cost)))?;
        Ok(Some(cost))
    }

    /// Decodes the OBJ objects' maps ahead, on every core: the default scene's fifteen PNGs
    /// are most of its load time (docs/performance.md). Best effort: a map that cannot be
    /// read, would pass the budget or does not decode is left to [`Ctx::image`], which
    /// reports it with its line.
    fn prefetch_images(&mut self, objects: &[ObjectFile]) {
        let path = |v: &Option<Spanned<MapValue>>| match v.as_ref().map(|v| v.get_ref()) {
            Some(MapValue::Path(p)) => Some(p.clone()),
            _ => None,
        };
        let mut wanted: Vec<(String, Channels)> = Vec::new();
        for o in objects.iter().filter(|o| o.gltf.is_none()) {
            let maps = [
                (path(&o.albedo), Channels::Rgb),
                (
                    o.normal.as_ref().map(|n| n.get_ref().clone()),
                    Channels::Rgb,
                ),
                (path(&o.metalness), Channels::First),
                (path(&o.roughness), Channels::First),
                (path(&o.occlusion), Channels::First),
            ];
            for (p, c) in maps {
                if let Some(p) = p.filter(|p| !wanted.iter().any(|(q, d)| q == p && *d == c)) {
                    wanted.push((p, c));
                }
            }
        }
        let mut costs: Vec<(String, u64)> = Vec::new();
        let mut jobs = Vec::new();
        for (rel, channels) in wanted {
            let Ok(bytes) = self
                .src
                .read(&rel, crate::input::MAX_IMAGE_FILE_BYTES, "an image")
            else {
                continue;
            };
            let cost = match self.fits_budget(&rel, &bytes, channels, &costs) {
                Ok(Some(cost)) => cost,
                Ok(None) => continue,
                Err(_) => break,
            };
            costs.push((rel.clone(), cost));
            jobs.push((self.src.show(&rel), rel, channels, bytes));
        }
        let decoded = crate::input::parallel_map(&jobs, |(shown, rel, c, bytes)| {
            let img = ImageData::decode(shown.clone(), bytes, *c).ok()?;
            Some(((rel.clone(), *c == Channels::Rgb), img))
        });
        self.images.extend(decoded.into_iter().flatten());
    }

    fn scalar(&mut self, v: &Spanned<MapValue>, what: &str) -> Result<ScalarMap> {
        match v.get_ref() {
            MapValue::Number(x) if (0.0..=1.0).contains(x) => Ok(ScalarMap::Constant(*x)),
            MapValue::Number(x) => {
                Err(self.err_at(v.span(), format!("{what} must be in 0..=1, not {x}")))
            }
            MapValue::Path(p) => {
                let p = Spanned::new(v.span(), p.clone());
                Ok(ScalarMap::Image(self.image(&p, Channels::First)?))
            }
            MapValue::Rgb(_) => Err(self.err_at(
                v.span(),
                format!("{what} is one number in 0..=1 or a path to a PNG, not [r, g, b]"),
            )),
        }
    }
}

/// Parses scene-file text. The look the settings start from: `look` (the command line's),
/// else the file's `[render] look`, else the viewer's for a file of glTF objects only that
/// sets no light and no environment, else the paper's.
pub(crate) fn load_text(
    text: &str,
    name: &Path,
    src: &dyn Source,
    look: Option<Look>,
) -> Result<Scene> {
    // Counted before parsing: a file of a million tables would take gigabytes to parse.
    for (header, max, what) in [
        ("[[object]]", super::MAX_OBJECTS, "objects"),
        ("[[light]]", super::MAX_LIGHTS, "lights"),
    ] {
        let n = text
            .lines()
            .filter(|l| l.trim_start().starts_with(header))
            .count();
        if n > max {
            return Err(Error::Scene {
                path: name.to_path_buf(),
                line: 0,
                column: 0,
                message: format!("has {n} {header} tables; at most {max} {what} fit in a scene"),
            });
        }
    }
    let file: SceneFile = toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
        let message = plain_words(e.message().trim());
        let message = match e.span().and_then(|s| key_before(text, s.start)) {
            Some(key) => format!("`{key}` {message}"),
            None => message.to_string(),
        };
        Error::Scene {
            path: name.to_path_buf(),
            line,
            column,
            message,
        }
    })?;
    let mut ctx = Ctx {
        text,
        name,
        src,
        meshes: HashMap::new(),
        images: HashMap::new(),
    };
    let mut scene = Scene::default();
    let look_key = file
        .render
        .as_ref()
        .and_then(|r| r.iter().find(|(k, _)| k.get_ref() == "look"));
    let look_word = match look_key {
        Some((_, v)) => match v.get_ref() {
            toml::Value::String(w) => Some(Spanned::new(v.span(), w.clone())),
            other => {
                return Err(ctx.err_at(
                    v.span(),
                    format!("`look` got {other}, expected \"paper\" or \"viewer\""),
                ))
            }
        },
        None => None,
    };
    let look = match (look, look_word.as_ref()) {
        (Some(look), _) => look,
        (None, Some(word)) => ctx.word(word)?,
        (None, None) => {
            let gltf_only = !file.object.is_empty() && file.object.iter().all(|o| o.gltf.is_some());
            let lit = !file.light.is_empty() || file.lights.is_some() || file.environment.is_some();
            if gltf_only && !lit {
                Look::Viewer
            } else {
                Look::Paper
            }
        }
    };
    scene.render = look.settings();
    if let Some(r) = &file.render {
        ctx.render(r, &mut scene.render)?;
    }
    ctx.prefetch_images(&file.object);
    ctx.objects(&file.object, &mut scene)?;
    ctx.lights(&file.light, &mut scene)?;
    if let Some(LightsFile { orbit: Some(o) }) = &file.lights {
        scene.orbit = Some(orbit_rig(o));
    }
    scene.environment = match &file.environment {
        Some(e) => Some(ctx.environment(e)?),
        None => look.environment(),
    };
    scene.camera = camera(&ctx, file.camera.as_ref(), look)?;
    let lights = scene.lights.len() + scene.orbit.map_or(0, |o| o.count as usize);
    if lights > super::MAX_LIGHTS {
        return Err(ctx.whole_file(format!(
            "has {lights} lights ({} [[light]] and the rig's {}): at most {} in a frame",
            scene.lights.len(),
            scene.orbit.map_or(0, |o| o.count),
            super::MAX_LIGHTS
        )));
    }
    super::budget::check(super::budget::items(&scene), None)
        .map_err(|m| ctx.whole_file(format!("the scene {m}")))?;
    let (lo, hi) = scene.bounds();
    if !(hi - lo).length().is_finite() {
        return Err(ctx.whole_file(format!(
            "places its objects between {lo} and {hi}: too far apart to frame or to shade in 32-bit floats; fix the `translate` / `scale` keys or the meshes"
        )));
    }
    if needs_framing(file.camera.as_ref()) && !scene.objects.is_empty() {
        frame_scene(
            &mut scene,
            file.camera.as_ref().is_none_or(|c| c.target.is_none()),
        );
    }
    Ok(scene)
}

impl Ctx<'_> {
    /// `word` parsed by its type's `FromStr`, the error at its position.
    fn word<T: std::str::FromStr<Err = String>>(&self, word: &Spanned<String>) -> Result<T> {
        word.get_ref()
            .parse()
            .map_err(|m| self.err_at(word.span(), m))
    }

    /// Applies `[render]`: every key a declared setting (or `look`), applied in the
    /// declarations' order, each checked at once so that an error names its key's line.
    fn render(&self, r: &RenderFile, s: &mut RenderSettings) -> Result<()> {
        use super::settings::declared::{apply, setting, unknown, Given, SETTINGS};
        for key in r.keys() {
            if key.get_ref() != "look" && setting(key.get_ref()).is_none() {
                return Err(self.err_at(key.span(), unknown(key.get_ref())));
            }
        }
        let given = |key: &str| r.iter().find(|(k, _)| k.get_ref() == key);
        for (i, declared) in SETTINGS.iter().enumerate() {
            let Some((key, value)) = given(declared.key) else {
                continue;
            };
            if let Some(other) = declared.conflicts.filter(|o| given(o).is_some()) {
                if SETTINGS[..i].iter().any(|s| s.key == other) {
                    return Err(self.err_at(
                        key.span(),
                        format!(
                            "`{other}` and `{}` both set the same: give one of them",
                            declared.key
                        ),
                    ));
                }
            }
            apply(s, declared, Given::Toml(value.get_ref()))
                .map_err(|m| self.err_at(value.span(), format!("`{}` {m}", key.get_ref())))?;
        }
        Ok(())
    }

    /// Loads every `[[object]]`.
    fn objects(&mut self, objects: &[ObjectFile], scene: &mut Scene) -> Result<()> {
        if objects.len() > MAX_OBJECTS {
            return Err(Error::Scene {
                path: self.name.to_path_buf(),
                line: 0,
                column: 0,
                message: format!(
                    "has {} objects; at most {MAX_OBJECTS} fit in the stencil buffer: merge some meshes",
                    objects.len(),
                ),
            });
        }
        for (i, o) in objects.iter().enumerate() {
            match (&o.mesh, &o.gltf) {
                (Some(mesh), None) => {
                    let object = self.object(i, o, mesh)?;
                    scene.objects.push(object);
                }
                (None, Some(gltf)) => self.gltf_object(o, gltf, scene)?,
                (Some(mesh), Some(_)) => {
                    return Err(self.err_at(
                        mesh.span(),
                        "give `mesh` (an OBJ file) or `gltf` (a glTF file), not both",
                    ))
                }
                (None, None) => {
                    return Err(self.whole_file(format!(
                        "[[object]] number {} has neither `mesh` (an OBJ file) nor `gltf` (a glTF file): give one",
                        i + 1
                    )))
                }
            }
        }
        if scene.objects.len() > super::MAX_SCENE_OBJECTS {
            return Err(self.whole_file(format!(
                "makes {} objects; at most {} fit in a scene",
                scene.objects.len(),
                super::MAX_SCENE_OBJECTS
            )));
        }
        Ok(())
    }

    /// A `gltf = "file"` object: the file's scene (or its node `node`), placed by the table's
    /// transform, its materials overridden by the table's map keys.
    fn gltf_object(
        &mut self,
        o: &ObjectFile,
        rel: &Spanned<String>,
        scene: &mut Scene,
    ) -> Result<()> {
        let node = o.node.as_ref().map(|n| n.get_ref().as_str());
        let g = super::gltf::load_from(self.src, rel.get_ref(), node)
            .map_err(|e| self.err_at(rel.span(), e.to_string()))?;
        let mut overrides = Material::default();
        self.material(o, &mut overrides)?;
        let first = scene.objects.len();
        scene.add_gltf_scene(g, transform_of(o));
        for object in &mut scene.objects[first..] {
            let m = &mut object.material;
            if o.albedo.is_some() {
                (m.albedo, m.factors.albedo) = (overrides.albedo.clone(), [1.0; 3]);
            }
            if o.normal.is_some() {
                (m.normal, m.factors.normal_scale) = (overrides.normal.clone(), 1.0);
            }
            if o.metalness.is_some() {
                (m.metalness, m.factors.metalness) = (overrides.metalness.clone(), 1.0);
            }
            if o.roughness.is_some() {
                (m.roughness, m.factors.roughness) = (overrides.roughness.clone(), 1.0);
            }
            if o.occlusion.is_some() {
                (m.occlusion, m.factors.occlusion_strength) = (overrides.occlusion.clone(), 1.0);
            }
            if let Some(name) = &o.name {
                object.name = format!("{name}: {}", object.name);
            }
        }
        Ok(())
    }

    /// The table's map keys, onto `material`.
    fn material(&mut self, o: &ObjectFile, material: &mut Material) -> Result<()> {
        if let Some(a) = &o.albedo {
            material.albedo = match a.get_ref() {
                MapValue::Rgb(c) if c.iter().all(|v| v.is_finite() && *v >= 0.0) => {
                    ColorMap::Constant(*c)
                }
                MapValue::Rgb(c) => {
                    return Err(self.err_at(
                        a.span(),
                        format!("`albedo` {c:?}: give finite values ≥ 0 (linear)"),
                    ))
                }
                MapValue::Path(p) => {
                    ColorMap::Image(self.image(&Spanned::new(a.span(), p.clone()), Channels::Rgb)?)
                }
                MapValue::Number(_) => {
                    return Err(
                        self.err_at(a.span(), "albedo is [r, g, b] (linear) or a path to a PNG")
                    )
                }
            };
        }
        if let Some(n) = &o.normal {
            material.normal = Some(self.image(n, Channels::Rgb)?);
        }
        for (value, slot, what) in [
            (&o.metalness, &mut material.metalness, "metalness"),
            (&o.roughness, &mut material.roughness, "roughness"),
            (&o.occlusion, &mut material.occlusion, "occlusion"),
        ] {
            if let Some(v) = value {
                *slot = self.scalar(v, what)?;
            }
        }
        if let Some(p) = &o.phong {
            if let Some(n) = &p.shininess {
                if n.get_ref().0 > 1e6 {
                    return Err(self.err_at(n.span(), "`shininess` is at most 1e6 (a mirror)"));
                }
            }
            material.phong = crate::scene::Phong {
                diffuse: p.diffuse.as_ref().map(|c| c.0.to_array()),
                specular: p.specular.as_ref().map(|c| c.0.to_array()),
                shininess: p.shininess.as_ref().map(|n| n.get_ref().0),
            };
        }
        Ok(())
    }

    fn object(&mut self, i: usize, o: &ObjectFile, mesh_rel: &Spanned<String>) -> Result<Object> {
        if let Some(n) = &o.node {
            return Err(self.err_at(
                n.span(),
                "`node` picks a node of a `gltf` file; this object is an OBJ `mesh`",
            ));
        }
        let mut material = Material::default();
        self.material(o, &mut material)?;
        let mesh = self.mesh(mesh_rel)?;
        if material.uses_images() && !mesh.has_uvs {
            return Err(self.err_at(
                mesh_rel.span(),
                format!(
                    "{} lacks texture coordinates (`vt`) on some or all of its faces, so texture \
                     maps cannot be applied: give every face UVs, or use constant values for \
                     this object's maps",
                    self.src.show(mesh_rel.get_ref()).display()
                ),
            ));
        }
        Ok(Object {
            name: o.name.clone().unwrap_or_else(|| {
                Path::new(mesh_rel.get_ref())
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| format!("object {i}"))
            }),
            mesh,
            material,
            transform: transform_of(o),
            placement: glam::Mat4::IDENTITY,
        })
    }

    /// `[environment]`: a map or a generated one, and how it is used.
    fn environment(&self, e: &Spanned<EnvironmentFile>) -> Result<super::environment::Environment> {
        use super::environment::{EnvBackground, EnvImage, EnvSource, Environment};
        let f = e.get_ref();
        let source = match (&f.map, &f.generated) {
            (Some(_), Some(g)) => {
                return Err(self.err_at(g.span(), "give `map` or `generated`, not both"))
            }
            (Some(m), None) => {
                let bytes = self.read(m, crate::input::MAX_IMAGE_FILE_BYTES, "an environment map")?;
                let name = self.src.show(m.get_ref());
                EnvSource::Map(
                    EnvImage::decode(&name, &bytes).map_err(|err| self.err_at(m.span(), err.to_string()))?,
                )
            }
            (None, Some(g)) => match g.get_ref().as_str() {
                "studio" => EnvSource::Studio,
                "room" => EnvSource::Room,
                "sky" => {
                    let sun = f.sun.as_ref().map_or(Vec3::new(0.3, 0.6, -0.74), |s| s.get_ref().vec3());
                    if sun.length() <= 1e-6 || !sun.is_finite() {
                        let span = f.sun.as_ref().map_or(g.span(), |s| s.span());
                        return Err(self.err_at(span, "`sun` is a direction: give a non-zero vector"));
                    }
                    let turbidity = match &f.turbidity {
                        None => 3.0,
                        Some(t) if super::sky::TURBIDITY_RANGE.contains(&(*t.get_ref() as f64)) => *t.get_ref(),
                        Some(t) => {
                            return Err(self.err_at(
                                t.span(),
                                format!(
                                    "turbidity {} is outside 2..=10, the range Preetham's sky was fitted for",
                                    t.get_ref()
                                ),
                            ))
                        }
                    };
                    EnvSource::Sky { sun: sun.normalize(), turbidity }
                }
                "uniform" => EnvSource::Uniform(f.color.as_ref().map_or(Vec3::ONE, |c| c.0).to_array()),
                other => {
                    return Err(self.err_at(
                        g.span(),
                        format!("unknown generated environment {other:?}: use \"room\", \"studio\", \"sky\" or \"uniform\""),
                    ))
                }
            },
            (None, None) => {
                return Err(self.err_at(e.span(), "[environment] needs `map = \"file.hdr\"` or `generated = \"room\" | \"studio\" | \"sky\" | \"uniform\"`"))
            }
        };
        let background = match f
            .background
            .as_ref()
            .map(|b| (b.get_ref().as_str(), b.span()))
        {
            None | Some(("map", _)) => EnvBackground::Map,
            Some(("blur", _)) => EnvBackground::Blur,
            Some(("ambient", _)) => EnvBackground::Ambient,
            Some((other, span)) => {
                return Err(self.err_at(
                    span,
                    format!("unknown background {other:?}: use \"map\", \"blur\" or \"ambient\""),
                ))
            }
        };
        let intensity = f.intensity.as_ref().map_or(1.0, |v| v.0);
        if intensity as f64 > super::environment::MAX_INTENSITY {
            return Err(self.err_at(
                e.span(),
                format!(
                    "`intensity` {intensity} is past {:e}: the map's radiance is scaled by it, \
                     and light that bright overflows the frame's floats; scale the exposure instead",
                    super::environment::MAX_INTENSITY
                ),
            ));
        }
        Ok(Environment {
            intensity,
            rotation_deg: f.rotation.as_ref().map_or(0.0, |v| v.0),
            background,
            keep_ambient: f.keep_ambient.unwrap_or(false),
            specular_occlusion: f.specular_occlusion.unwrap_or(false),
            energy_compensation: f.energy_compensation.unwrap_or(false),
            ..Environment::new(source)
        })
    }

    /// Loads every `[[light]]`.
    fn lights(&self, lights: &[LightFile], scene: &mut Scene) -> Result<()> {
        for (i, l) in lights.iter().enumerate() {
            let light = self.light(i, l)?;
            scene.lights.push(light);
        }
        Ok(())
    }

    fn light(&self, i: usize, l: &LightFile) -> Result<Light> {
        let kind = l.kind.as_ref().map_or("point", |k| k.get_ref().as_str());
        let kind_span = l.kind.as_ref().map_or(0..0, |k| k.span());
        let at = |what: &str| {
            self.err_at(
                kind_span.clone(),
                format!("light {} ({kind}) needs `{what}`", i + 1),
            )
        };
        let direction = match &l.direction {
            Some(d) => {
                let v = d.get_ref().vec3();
                if v.length_squared() <= 1e-24 || !v.is_finite() {
                    return Err(self.err_at(d.span(), "direction must be a non-zero vector"));
                }
                Some(v.normalize())
            }
            None => None,
        };
        let light_kind = match kind {
            "point" => LightKind::Point,
            "spot" => {
                let outer = l.outer.as_ref().map_or(30.0, |o| o.get_ref().0);
                let inner = l.inner.as_ref().map_or(outer * 0.8, |i| i.get_ref().0);
                if !(0.0 < outer && outer < 89.0) {
                    let span = l.outer.as_ref().map_or(kind_span.clone(), |o| o.span());
                    return Err(self.err_at(
                        span,
                        format!("`outer` {outer}: a spot light's outer half angle must be above 0 and below 89 degrees"),
                    ));
                }
                if !(0.0 <= inner && inner <= outer) {
                    let span = l.inner.as_ref().map_or(kind_span.clone(), |i| i.span());
                    return Err(self.err_at(
                        span,
                        format!("`inner` {inner}: give 0 ≤ inner ≤ outer ({outer}) degrees"),
                    ));
                }
                LightKind::Spot {
                    direction: direction.ok_or_else(|| at("direction"))?,
                    inner_deg: inner,
                    outer_deg: outer,
                }
            }
            "directional" => LightKind::Directional {
                direction: direction.ok_or_else(|| at("direction"))?,
            },
            other => {
                return Err(self.err_at(
                    kind_span,
                    format!(
                        "unknown light kind {other:?}: use \"point\", \"spot\" or \"directional\""
                    ),
                ));
            }
        };
        let position = match (&l.position, kind) {
            (Some(p), _) => p.vec3(),
            (None, "directional") => Vec3::ZERO,
            (None, _) => return Err(at("position")),
        };
        Ok(Light {
            kind: light_kind,
            position,
            color: l.color.as_ref().map_or(Vec3::ONE, |c| c.0),
            intensity: l.intensity.as_ref().map_or(50.0, |v| v.0),
            shadow: l.shadow.unwrap_or(true),
            shadow_map_size: l.shadow_map_size.as_ref().map(|s| s.0),
            range: l.range.as_ref().map(|r| r.get_ref().0),
            spot_ramp: match &l.falloff {
                None => SpotRamp::Smoothstep,
                Some(f) => match f.get_ref().as_str() {
                    "smoothstep" => SpotRamp::Smoothstep,
                    "gltf" => SpotRamp::Squared,
                    other => {
                        return Err(self.err_at(
                            f.span(),
                            format!("`falloff` {other:?}: give \"smoothstep\" (pbr-gl's) or \"gltf\" (KHR_lights_punctual's t²)"),
                        ))
                    }
                },
            },
        })
    }
}

fn transform_of(o: &ObjectFile) -> Transform {
    Transform {
        translate: o.translate.as_ref().map_or(Vec3::ZERO, Point::vec3),
        rotate_deg: o.rotate.as_ref().map_or(Vec3::ZERO, Point::vec3),
        scale: o.scale.as_ref().map_or(Vec3::ONE, |s| s.0),
    }
}

fn orbit_rig(o: &OrbitRigFile) -> OrbitRig {
    let d = OrbitRig::default();
    OrbitRig {
        count: o.count.as_ref().map_or(d.count, |c| c.0),
        radius: o.radius.as_ref().map_or(d.radius, |r| r.0),
        center: o.center.as_ref().map_or(d.center, Point::vec3),
        color: o.color.as_ref().map_or(d.color, |c| c.0),
        intensity: o.intensity.as_ref().map_or(d.intensity, |v| v.0),
        elevation_deg: o.elevation.as_ref().map_or(d.elevation_deg, |v| v.0),
        swing_deg: o.swing.as_ref().map_or(d.swing_deg, |v| v.0),
    }
}

/// The camera `[camera]` describes (the original's where it says nothing), checked: a finite
/// eye and target apart from each other, 0 < fov_y < 170, near < far, |phi| ≤ 90, and not both
/// `eye` and `orbit`.
fn camera(ctx: &Ctx, file: Option<&CameraFile>, look: Look) -> Result<Camera> {
    let (theta_deg, phi_deg) = look.orbit();
    let mut camera = Camera {
        theta_deg,
        phi_deg,
        ..Camera::default()
    };
    let Some(c) = file else {
        return Ok(camera);
    };
    if let (Some(e), Some(_)) = (&c.eye, &c.orbit) {
        return Err(ctx.err_at(
            e.span(),
            "`eye` and `orbit` both place the camera: give one of them",
        ));
    }
    if let Some(v) = &c.target {
        camera.target = v.get_ref().vec3();
    }
    if let Some(v) = &c.fov_y {
        if v.get_ref().0 >= 170.0 {
            return Err(ctx.err_at(
                v.span(),
                format!(
                    "`fov_y` {}: give a field of view below 170 degrees",
                    v.get_ref().0
                ),
            ));
        }
        camera.fov_y_deg = v.get_ref().0;
    }
    if let Some(v) = &c.near {
        camera.near = v.get_ref().0;
    }
    if let Some(v) = &c.far {
        camera.far = v.get_ref().0;
    }
    if camera.near >= camera.far {
        let span = c
            .far
            .as_ref()
            .or(c.near.as_ref())
            .map_or(0..0, |v| v.span());
        return Err(ctx.err_at(
            span,
            format!(
                "`near` {} must be less than `far` {}",
                camera.near, camera.far
            ),
        ));
    }
    if let Some(o) = &c.orbit {
        let o = o.get_ref();
        camera.theta_deg = o.theta.as_ref().map_or(camera.theta_deg, |v| v.0);
        if let Some(phi) = &o.phi {
            if phi.get_ref().0.abs() > 90.0 {
                return Err(ctx.err_at(
                    phi.span(),
                    format!(
                        "`phi` {}: the elevation is within ±90 degrees",
                        phi.get_ref().0
                    ),
                ));
            }
            camera.phi_deg = phi.get_ref().0;
        }
        if let Some(d) = &o.distance {
            camera.distance = d.0;
        }
    }
    if let Some(e) = &c.eye {
        let eye = e.get_ref().vec3();
        if (eye - camera.target).length() < 1e-6 {
            return Err(ctx.err_at(
                e.span(),
                "`eye` is at `target`: the camera would look nowhere",
            ));
        }
        camera.set_eye(eye);
    }
    Ok(camera)
}

/// Whether the file leaves the camera's distance open (no `eye`, no orbit `distance`).
fn needs_framing(file: Option<&CameraFile>) -> bool {
    file.is_none_or(|c| {
        c.eye.is_none()
            && c.orbit
                .as_ref()
                .is_none_or(|o| o.get_ref().distance.is_none())
    })
}

/// Frames the whole scene: the distance at which its bounds fill the view, looking at its
/// centre when `fit_target`.
pub(crate) fn frame_scene(scene: &mut Scene, fit_target: bool) {
    let (lo, hi) = scene.bounds();
    if fit_target {
        scene.camera.target = (lo + hi) / 2.0;
    }
    let t = scene.camera.target;
    let radius = [lo, hi]
        .iter()
        .flat_map(|a| [lo, hi].map(move |b| (a, b)))
        .flat_map(|(a, b)| [lo, hi].map(move |c| Vec3::new(a.x, b.y, c.z)))
        .map(|corner| (corner - t).length())
        .fold(0.0f32, f32::max);
    // Every vertex at one point: frame a unit around it (a distance of 0 sees nothing).
    let radius = if radius > 1e-6 * (1.0 + t.length()) {
        radius
    } else {
        log::warn!("the scene's objects all lie at one point ({t}); framed as if 1 across");
        0.5
    };
    let aspect = scene.render.width as f32 / scene.render.height as f32;
    scene.camera.distance = scene.camera.framing_distance(radius, aspect);
    scene.camera.far = scene.camera.far.max(scene.camera.distance + 2.0 * radius);
    scene.camera.near = scene.camera.near.min(scene.camera.distance * 0.05);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::RenderSettings;

    fn parse(text: &str) -> Result<Scene> {
        load_text(
            text,
            Path::new("test.toml"),
            &DirSource(std::path::PathBuf::from(".")),
            None,
        )
    }

    fn scene_error(text: &str) -> (usize, usize, String) {
        match parse(text) {
            Err(Error::Scene {
                line,
                column,
                message,
                ..
            }) => (line, column, message),
            Err(e) => panic!("not a scene error: {e}"),
            Ok(_) => panic!("parsed"),
        }
    }

    #[test]
    fn empty_file_gives_the_original_defaults() {
        let s = parse("").unwrap();
        assert_eq!(s.render, RenderSettings::default());
        assert_eq!(s.camera, Camera::default());
        assert!(s.objects.is_empty() && s.lights.is_empty() && s.orbit.is_none());
    }

    #[test]
    fn unknown_keys_and_bad_values_point_at_line_and_column() {
        let (l, c, m) = scene_error("[render]\nwidth = 64\nexposur = 0.1\n");
        assert_eq!((l, c), (3, 1), "{m}");
        assert!(m.contains("exposur"), "{m}");
        let (l, _, m) = scene_error("[render]\ngamma = \"srbg\"\n");
        assert_eq!(l, 2);
        assert!(m.contains("srbg"), "{m}");
        let (l, _, m) = scene_error("[render]\nambient = \"4d479\"\n");
        assert_eq!(l, 2);
        assert!(m.contains("hex"), "{m}");
        let (l, _, _) = scene_error("[render]\nwidth = 0\n");
        assert_eq!(l, 2);
        let (l, _, _) = scene_error("[render]\nexposure = \"high\"\n");
        assert_eq!(l, 2);
    }

    #[test]
    fn missing_mesh_names_the_file_and_the_line() {
        let (l, c, m) = scene_error("\n[[object]]\nmesh = \"nope/missing.obj\"\n");
        assert_eq!((l, c), (3, 8));
        assert!(m.contains("missing.obj"), "{m}");
    }

    #[test]
    fn lights_and_colours_parse() {
        let s = parse(
            "[render]\ngamma = \"srgb\"\nambient = [0.1, 0.2, 0.3]\n\
             [[light]]\nposition = [1, 2, 3]\ncolor = \"ff0000\"\nintensity = 10\n\
             [lights]\norbit = { count = 3, radius = 5.0 }\n",
        )
        .unwrap();
        assert_eq!(s.render.gamma, crate::scene::Gamma::Srgb);
        assert_eq!(s.render.ambient, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(s.lights[0].color, Vec3::X);
        assert_eq!(s.lights_at(0.0).len(), 4);
    }

    #[test]
    fn a_texture_on_a_mesh_without_uvs_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("nouv.obj"),
            "v 0 0 0\nv 1 0 0\nv 0 0 -1\nf 1 2 3\n",
        )
        .unwrap();
        image::GrayImage::from_pixel(2, 2, image::Luma([100]))
            .save(dir.path().join("r.png"))
            .unwrap();
        let text = "[[object]]\nmesh = \"nouv.obj\"\nroughness = \"r.png\"\n";
        let e = load_text(
            text,
            Path::new("s.toml"),
            &DirSource(dir.path().to_path_buf()),
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("s.toml:2:8") && e.contains("nouv.obj") && e.contains("texture coordinates"),
            "{e}"
        );
        // Constant maps are fine without UVs.
        let text = "[[object]]\nmesh = \"nouv.obj\"\nroughness = 0.3\n";
        assert!(load_text(
            text,
            Path::new("s.toml"),
            &DirSource(dir.path().to_path_buf()),
            None,
        )
        .is_ok());
    }

    #[test]
    fn every_number_is_checked_where_it_is_written_and_named() {
        let obj = "[[object]]\nmesh = \"m.obj\"\n";
        let cases: Vec<(String, usize, &str)> = vec![
            ("[render]\nexposure = nan\n".into(), 2, "`exposure`"),
            ("[[light]]\nposition = [0, nan, 0]\n".into(), 2, "`position`"),
            ("[[light]]\nposition = [0, 1, 0]\nintensity = inf\n".into(), 3, "`intensity`"),
            ("[[light]]\nposition = [0, 1, 0]\nintensity = -5\n".into(), 3, "≥ 0"),
            ("[lights]\norbit = { intensity = nan }\n".into(), 2, "`intensity`"),
            ("[lights]\norbit = { center = [inf, 0, 0] }\n".into(), 2, "`center`"),
            ("[lights]\norbit = { swing = nan }\n".into(), 2, "`swing`"),
            ("[lights]\norbit = { count = 100000 }\n".into(), 2, "0..=256"),
            ("[camera]\neye = [nan, 0, 0]\n".into(), 2, "`eye`"),
            ("[camera]\ntarget = [0, inf, 0]\n".into(), 2, "`target`"),
            ("[camera]\neye = [0, 0, 0]\n".into(), 2, "at `target`"),
            ("[camera]\nfov_y = 180\n".into(), 2, "below 170"),
            ("[camera]\nfov_y = 179.9\n".into(), 2, "below 170"),
            ("[camera]\nnear = 1.0\nfar = 1.0\n".into(), 3, "less than `far`"),
            ("[camera]\nnear = 2.0\nfar = 1.0\n".into(), 3, "less than `far`"),
            ("[camera]\norbit = { phi = 95 }\n".into(), 2, "±90"),
            ("[camera]\norbit = { theta = 1 }\neye = [1, 2, 3]\n".into(), 3, "give one"),
            ("[render]\nshadow_bias = { constant = nan }\n".into(), 2, "`constant`"),
            (format!("{obj}rotate = [nan, 0, 0]\n"), 3, "`rotate`"),
            (format!("{obj}translate = [0, 0, inf]\n"), 3, "`translate`"),
            (format!("{obj}scale = [1, 0, 1]\n"), 3, "non-zero"),
            (format!("{obj}albedo = [nan, 0, 0]\n"), 3, "`albedo`"),
            ("[[light]]\nkind = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ninner = 0\nouter = 0\n".into(), 6, "above 0"),
        ];
        for (text, line, want) in cases {
            let (l, _, m) = scene_error(&text);
            assert!(m.contains(want) && l == line, "{text:?}: line {l}: {m}");
        }
    }

    #[test]
    fn too_many_tables_are_counted_before_parsing() {
        let text = "[[object]]\nmesh = \"a.obj\"\n".repeat(100_000);
        let start = std::time::Instant::now();
        let (l, _, m) = scene_error(&text);
        assert!(l == 0 && m.contains("100000 [[object]] tables"), "{m}");
        assert!(start.elapsed().as_secs_f32() < 2.0);
        let e = parse(&"[[light]]\nposition = [0, 1, 0]\n".repeat(300)).unwrap_err();
        assert!(e.to_string().contains("at most 256 lights"), "{e}");
    }

    #[test]
    fn serde_jargon_becomes_plain_words() {
        for (text, want, not) in [
            (
                "[render]\nwidth = \"big\"\n",
                "expected a whole number",
                "i64",
            ),
            (
                "[camera]\norbit = [1, 2]\n",
                "expected a table",
                "OrbitFile",
            ),
            ("camera = 5\n", "expected a table", "CameraFile"),
            (
                "[lights]\norbit = { count = 1.5 }\n",
                "the number `1.5`",
                "floating point",
            ),
        ] {
            let (_, _, m) = scene_error(text);
            assert!(m.contains(want) && !m.contains(not), "{text:?}: {m}");
        }
    }

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }
}
