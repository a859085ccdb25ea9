//! The scene file's shape, as serde reads it. `deny_unknown_fields` everywhere: a typo is an
//! error, never silently ignored.

use super::values::*;
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SceneFile {
    pub(super) camera: Option<CameraFile>,
    pub(super) render: Option<RenderFile>,
    #[serde(default)]
    pub(super) object: Vec<ObjectFile>,
    #[serde(default)]
    pub(super) light: Vec<LightFile>,
    pub(super) lights: Option<LightsFile>,
    pub(super) environment: Option<Spanned<EnvironmentFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct EnvironmentFile {
    pub(super) map: Option<Spanned<String>>,
    pub(super) generated: Option<Spanned<String>>,
    pub(super) sun: Option<Spanned<Point>>,
    pub(super) turbidity: Option<Spanned<f32>>,
    pub(super) color: Option<Color>,
    pub(super) intensity: Option<NonNegative>,
    pub(super) rotation: Option<Finite>,
    pub(super) background: Option<Spanned<String>>,
    pub(super) keep_ambient: Option<bool>,
    pub(super) specular_occlusion: Option<bool>,
    pub(super) energy_compensation: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CameraFile {
    pub(super) orbit: Option<Spanned<OrbitFile>>,
    pub(super) eye: Option<Spanned<Point>>,
    pub(super) target: Option<Spanned<Point>>,
    pub(super) fov_y: Option<Spanned<Positive>>,
    pub(super) near: Option<Spanned<Positive>>,
    pub(super) far: Option<Spanned<Positive>>,
    /// OpenCV's K, in pixels of the `[render]` image.
    pub(super) intrinsics: Option<Spanned<IntrinsicsFile>>,
    /// Camera-to-world, OpenCV's axes (x right, y down, z forward), four rows of four.
    pub(super) pose: Option<Spanned<[[f64; 4]; 4]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct IntrinsicsFile {
    pub(super) fx: Positive,
    pub(super) fy: Positive,
    pub(super) cx: Finite,
    pub(super) cy: Finite,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct OrbitFile {
    pub(super) theta: Option<Finite>,
    pub(super) phi: Option<Spanned<Finite>>,
    pub(super) distance: Option<Positive>,
}

/// `[render]`: `look`, then any of the declared settings by key ([`crate::scene::settings::declared`]),
/// each value kept with its position for errors.
pub(super) type RenderFile = std::collections::BTreeMap<Spanned<String>, Spanned<toml::Value>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObjectFile {
    pub(super) name: Option<String>,
    pub(super) mesh: Option<Spanned<String>>,
    pub(super) gltf: Option<Spanned<String>>,
    pub(super) node: Option<Spanned<String>>,
    pub(super) albedo: Option<Spanned<MapValue>>,
    pub(super) normal: Option<Spanned<String>>,
    pub(super) metalness: Option<Spanned<MapValue>>,
    pub(super) roughness: Option<Spanned<MapValue>>,
    pub(super) occlusion: Option<Spanned<MapValue>>,
    pub(super) phong: Option<PhongFile>,
    pub(super) translate: Option<Point>,
    pub(super) rotate: Option<Point>,
    pub(super) scale: Option<ScaleValue>,
}

/// `phong = { diffuse = …, specular = …, shininess = … }`: an object's own Blinn-Phong
/// parameters (for `shading = "phong"`); each left out is converted from its maps.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PhongFile {
    pub(super) diffuse: Option<Color>,
    pub(super) specular: Option<Color>,
    pub(super) shininess: Option<Spanned<NonNegative>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LightFile {
    pub(super) kind: Option<Spanned<String>>,
    pub(super) position: Option<Point>,
    pub(super) direction: Option<Spanned<Point>>,
    pub(super) inner: Option<Spanned<Finite>>,
    pub(super) outer: Option<Spanned<Finite>>,
    pub(super) color: Option<Color>,
    pub(super) intensity: Option<NonNegative>,
    pub(super) shadow: Option<bool>,
    pub(super) shadow_map_size: Option<Size>,
    pub(super) range: Option<Spanned<Positive>>,
    pub(super) falloff: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LightsFile {
    pub(super) orbit: Option<OrbitRigFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct OrbitRigFile {
    pub(super) count: Option<LightCount>,
    pub(super) radius: Option<Positive>,
    pub(super) center: Option<Point>,
    pub(super) color: Option<Color>,
    pub(super) intensity: Option<NonNegative>,
    pub(super) elevation: Option<Finite>,
    pub(super) swing: Option<Finite>,
}
