//! What is rendered: objects (mesh + four maps + placement), lights, the camera and the render
//! settings. A [`Scene`] is built in code or loaded from a TOML scene file (`docs/scene-format.md`).

pub mod budget;
mod builtin;
mod camera;
pub mod environment;
pub(crate) mod file;
mod from_gltf;
pub mod gltf;
mod image;
mod light;
mod material;
mod mesh;
mod object;
mod overrides;
mod settings;
pub mod sky;
pub(crate) mod source;

pub use self::image::{Channels, ImageData, Pixels, Sampling, Wrap};
pub use builtin::DEFAULT_SCENE_FILES;
pub use camera::{direction, is_rigid, Camera, Intrinsics};
pub use light::{Light, LightKind, OrbitRig, SpotRamp};
pub use material::{AlphaMask, ColorMap, Factors, Material, Phong, ScalarMap};
pub use mesh::{smooth_normals, tangent_frames, MeshData, MAX_OBJ_BYTES};
pub use object::{Object, Transform};
pub use overrides::{environment_named, BuiltinScene, Overrides, RenderFlags, SceneChoice};
pub use settings::declared;
pub use settings::{
    loop_batch, Antialiasing, GBufferLayout, Gamma, LightingMode, Look, OwnedSettings,
    PassSettings, RenderSettings, Shading, ShadowCull, ShadowFilter, ShadowSettings, ToneMapper,
    LOOP_LIGHTS, MAX_SIZE,
};

/// The paper's G-buffer tells at most this many objects apart, by an 8-bit stencil value
/// (0 = background); a scene with more (a glTF file of many primitives) is drawn with the
/// material-layer G-buffer, which needs no per-object lighting draws.
pub const MAX_OBJECTS: usize = 255;

/// At most this many objects in a scene loaded from files (each costs a draw per pass).
pub const MAX_SCENE_OBJECTS: usize = 65536;

/// At most this many lights in a frame (fixed and the rig's together): each costs a shadow pass
/// and a lighting pass, about 0.07 s at 1024² on llvmpipe, so 256 lights are already ~20 s a
/// frame there.
pub const MAX_LIGHTS: usize = 256;

use crate::error::Result;
use glam::Vec3;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Everything needed to render a frame.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Size and final-pass settings.
    pub render: RenderSettings,
    /// The objects, drawn in order (at most 255: each gets a stencil value).
    pub objects: Vec<Object>,
    /// Fixed point lights.
    pub lights: Vec<Light>,
    /// The original's orbiting rig, if any.
    pub orbit: Option<OrbitRig>,
    /// Light from an environment (beyond the paper), if any.
    pub environment: Option<environment::Environment>,
}

impl Scene {
    /// Loads a scene file, or a glTF file (`.gltf` / `.glb`, as [`Scene::from_gltf`] with its
    /// first camera); paths in a scene file are relative to its folder.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        Self::load_with(path, None)
    }

    /// [`Scene::load`] from the given look instead of the file's own (a scene file's
    /// `[render] look`, or the one its contents imply; a glTF file's: the viewer look).
    pub fn load_with(path: impl AsRef<Path>, look: Option<Look>) -> Result<Self> {
        if is_gltf(path.as_ref()) {
            return Self::from_gltf_with(path, None, look.unwrap_or(Look::Viewer));
        }
        let start = std::time::Instant::now();
        let scene = file::load_path(path.as_ref(), look)?;
        log::debug!(
            "scene {} loaded (parsed, meshes and maps decoded) in {:.1} ms",
            path.as_ref().display(),
            start.elapsed().as_secs_f64() * 1e3
        );
        Ok(scene)
    }

    /// Parses scene-file text; `base` is the folder its paths are relative to and `name` the
    /// name used in error messages.
    pub fn from_toml(text: &str, name: impl AsRef<Path>, base: impl AsRef<Path>) -> Result<Self> {
        file::load_text(
            text,
            name.as_ref(),
            &source::DirSource(base.as_ref().to_path_buf()),
            None,
        )
    }

    /// The material sweep: a 7 x 7 grid of spheres, metalness 0 → 1 from left to right and
    /// roughness 0 → 1 from top to bottom (each clamped to the shader's 0.03 minimum), albedo
    /// (0.5, 0, 0) as LearnOpenGL's lighting chapter, four white point lights in front, a dark
    /// ambient, exposure 1; seen from the front.
    pub fn spheres() -> Self {
        let mesh = Arc::new(MeshData::uv_sphere(0.4, 48, 24));
        let mut scene = Scene::default();
        for row in 0..7 {
            for col in 0..7 {
                let material = Material {
                    albedo: ColorMap::Constant([0.5, 0.0, 0.0]),
                    metalness: ScalarMap::Constant(col as f32 / 6.0),
                    roughness: ScalarMap::Constant(row as f32 / 6.0),
                    // Closed spheres: their back faces are never seen, so they are culled
                    // (half the triangles of the G-buffer pass, which this many small
                    // spheres bound; docs/performance.md).
                    double_sided: false,
                    ..Material::default()
                };
                let transform = Transform {
                    translate: Vec3::new((col as f32 - 3.0) * 1.0, (3.0 - row as f32) * 1.0, 0.0),
                    ..Transform::default()
                };
                let name = format!(
                    "metalness {:.2}, roughness {:.2}",
                    col as f32 / 6.0,
                    row as f32 / 6.0
                );
                scene
                    .objects
                    .push(Object::new(name, mesh.clone(), material, transform));
            }
        }
        for (x, y) in [(-4.0, 4.0), (4.0, 4.0), (-4.0, -4.0), (4.0, -4.0)] {
            let mut l = Light::point(Vec3::new(x, y, 6.0), Vec3::ONE, 150.0);
            l.shadow = false;
            scene.lights.push(l);
        }
        scene.render.ambient = Vec3::splat(0.03);
        scene.render.exposure = 1.0;
        scene.camera = Camera {
            theta_deg: 90.0,
            phi_deg: 0.0,
            ..Camera::default()
        };
        file::frame_scene(&mut scene, true);
        scene
    }

    /// The built-in default scene (its files are compiled into the library).
    pub fn default_scene() -> Result<Self> {
        Self::default_scene_with(None)
    }

    /// The built-in default scene from the given look (its own: the paper's).
    pub fn default_scene_with(look: Option<Look>) -> Result<Self> {
        let start = std::time::Instant::now();
        let scene = file::load_embedded(DEFAULT_SCENE_FILES, look)?;
        log::debug!(
            "default scene loaded (meshes and maps decoded) in {:.1} ms",
            start.elapsed().as_secs_f64() * 1e3
        );
        Ok(scene)
    }

    /// All lights at time `t`: the fixed ones, then the rig's.
    pub fn lights_at(&self, t: f32) -> Vec<Light> {
        let mut lights = self.lights.clone();
        if let Some(rig) = &self.orbit {
            lights.extend(rig.lights(t));
        }
        lights
    }

    /// The files the scene was read from that still exist: its meshes, maps and environment
    /// map (not the scene file itself, which the caller knows). For refusing an output that
    /// would overwrite an input.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let mut names: Vec<&Path> = Vec::new();
        for o in &self.objects {
            names.push(&o.mesh.name);
            names.extend(o.material.images().map(|i| i.name.as_path()));
        }
        if let Some(environment::EnvSource::Map(img)) = self.environment.as_ref().map(|e| &e.source)
        {
            names.push(&img.name);
        }
        let mut files: Vec<PathBuf> = names
            .into_iter()
            .map(|n| {
                // A map of one channel is named "file.png (green)".
                let text = n.to_string_lossy();
                match text.rsplit_once(" (") {
                    Some((file, _)) if text.ends_with(')') => PathBuf::from(file),
                    _ => n.to_path_buf(),
                }
            })
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        files.dedup();
        files
    }

    /// Whether the camera can see any of the objects: `false` when the objects' bounding box
    /// lies wholly outside one plane of the view's frustum (behind the camera, past the far
    /// plane, off to a side) — the image would be the background alone.
    pub fn camera_sees_objects(&self) -> bool {
        if self.objects.is_empty() {
            return true;
        }
        let (lo, hi) = self.bounds();
        let aspect = self.render.width as f32 / self.render.height.max(1) as f32;
        let vp = self.camera.projection(aspect) * self.camera.view();
        let clip: Vec<glam::Vec4> = (0..8)
            .map(|i| {
                let c = Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                vp * c.extend(1.0)
            })
            .collect();
        // Each plane of the frustum: -w ≤ x, y, z ≤ w.
        let outside = |f: &dyn Fn(&glam::Vec4) -> bool| clip.iter().all(f);
        !(outside(&|c| c.x < -c.w)
            || outside(&|c| c.x > c.w)
            || outside(&|c| c.y < -c.w)
            || outside(&|c| c.y > c.w)
            || outside(&|c| c.z < -c.w)
            || outside(&|c| c.z > c.w))
    }

    /// World-space bounds (min, max) of all objects; a unit box at the origin when empty.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for o in &self.objects {
            let m = o.model_matrix();
            for p in &o.mesh.positions {
                let w = m.transform_point3(Vec3::from_array(*p));
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
        if lo.x > hi.x {
            (Vec3::splat(-0.5), Vec3::splat(0.5))
        } else {
            (lo, hi)
        }
    }
}

impl Look {
    /// The environment this look lights a scene by when the scene names none: none for the
    /// paper's; for the viewer's the neutral room, blurred as the background, with specular
    /// occlusion and the energy the single-scattering lobe loses put back.
    pub fn environment(self) -> Option<environment::Environment> {
        match self {
            Look::Paper => None,
            Look::Viewer => Some(environment::Environment {
                background: environment::EnvBackground::Blur,
                specular_occlusion: true,
                energy_compensation: true,
                ..environment::Environment::new(environment::EnvSource::Room)
            }),
        }
    }
}

impl Scene {
    /// Puts the scene in `look`: its render settings (keeping the image size), the look's
    /// environment where the scene has none of its own. For scenes built in code; files take
    /// their look when they are loaded ([`Scene::load_with`]).
    pub fn apply_look(&mut self, look: Look) {
        let (width, height) = (self.render.width, self.render.height);
        self.render = RenderSettings {
            width,
            height,
            ..look.settings()
        };
        if self.environment.is_none() {
            self.environment = look.environment();
        }
    }
}

/// Whether `path` names a glTF file (`.gltf` or `.glb`, any case).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// Parses `rrggbb` (optionally with a leading `#`) as bytes/255, the original program's way.
pub fn hex_color(s: &str) -> Option<Vec3> {
    let s = s.strip_prefix('#').unwrap_or(s);
    if s.len() != 6 || !s.chars().all(|c| c.is_ascii_hexdigit()) {
        return None;
    }
    let byte = |i: usize| {
        u8::from_str_radix(&s[i..i + 2], 16)
            .ok()
            .map(|b| b as f32 / 255.0)
    };
    Some(Vec3::new(byte(0)?, byte(2)?, byte(4)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_camera_looking_away_sees_no_objects() {
        let mut scene = Scene::default_scene().unwrap();
        assert!(scene.camera_sees_objects());
        // The target behind the eye: every object behind the camera.
        let eye = scene.camera.eye();
        scene.camera.target = eye + (eye - scene.camera.target).normalize() * 2.0;
        scene.camera.set_eye(eye);
        assert!(!scene.camera_sees_objects());
    }

    #[test]
    fn default_camera_looks_along_minus_one_minus_one_minus_one() {
        let c = Camera::default();
        let d = c.eye().normalize();
        assert!((d - Vec3::ONE.normalize()).length() < 1e-4, "{d}");
        let mut c2 = c;
        c2.set_eye(c.eye());
        assert!((c2.theta_deg - 45.0).abs() < 1e-3 && (c2.phi_deg - 35.264).abs() < 1e-3);
    }

    #[test]
    fn orbit_rig_matches_the_original() {
        let rig = OrbitRig::default();
        let l = rig.lights(0.0);
        assert_eq!(l.len(), 5);
        assert!((l[0].intensity - 50.0).abs() < 1e-6);
        for x in &l {
            assert!((x.position.length() - 7.0).abs() < 1e-4);
        }
        // Light 1 at t = 0: θ = 72°, φ = 45°·sin 72°.
        let phi = 45.0f32 * 72f32.to_radians().sin();
        assert!((l[1].position - 7.0 * direction(72.0, phi)).length() < 1e-4);
    }

    #[test]
    fn hex_colours_are_bytes_over_255() {
        assert_eq!(
            hex_color("ff0080"),
            Some(Vec3::new(1.0, 0.0, 128.0 / 255.0))
        );
        assert_eq!(hex_color("#000000"), Some(Vec3::ZERO));
        assert_eq!(hex_color("ff00"), None);
        assert_eq!(hex_color("gg0000"), None);
    }

    #[test]
    fn transform_applies_scale_then_x_y_z_rotations_then_translation() {
        let t = Transform {
            translate: Vec3::new(1.0, 0.0, 0.0),
            rotate_deg: Vec3::new(90.0, 90.0, 0.0),
            scale: Vec3::splat(2.0),
        };
        // +Y → scale → (0,2,0) → Rx 90° → (0,0,2) → Ry 90° → (2,0,0) → +T → (3,0,0).
        let p = t.matrix().transform_point3(Vec3::Y);
        assert!((p - Vec3::new(3.0, 0.0, 0.0)).length() < 1e-5, "{p}");
    }
}
