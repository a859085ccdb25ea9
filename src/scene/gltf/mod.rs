//! glTF 2.0 input (`.gltf` with `.bin` and images, `.gltf` with data URIs, `.glb`): the file's
//! scene (node hierarchy, instancing, several primitives per mesh), its metallic-roughness
//! materials, its KHR_lights_punctual lights and its cameras, as pbr-gl objects, lights and
//! cameras. docs/gltf.md lists what is read, what partly and what not.
//!
//! The gltf crate parses and validates the JSON; buffers, accessors and the GLB container are
//! read here, checked byte by byte, so that no malformed file can panic or make an allocation
//! sized by a count nothing vouches for.

mod accessor;
mod container;
mod extensions;
mod material;
mod primitive;

pub use container::MAX_GLTF_FILE_BYTES;
pub use extensions::SUPPORTED as SUPPORTED_EXTENSIONS;
pub use primitive::mikktspace;

use super::source::Source;
use super::{Camera, Light, LightKind, Object, SpotRamp, Transform};
use crate::error::{Error, Result};
use glam::{Mat4, Vec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What a glTF file holds, converted.
#[derive(Clone, Debug, Default)]
pub struct GltfScene {
    /// One object per primitive per node, placed by the node's world matrix.
    pub objects: Vec<Object>,
    /// KHR_lights_punctual lights at their nodes.
    pub lights: Vec<Light>,
    /// Cameras at their nodes, in node order, with their glTF aspect ratio when given.
    pub cameras: Vec<GltfCamera>,
}

/// A glTF camera placed in the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfCamera {
    /// The camera's or its node's name.
    pub name: String,
    /// As a pbr-gl camera (its target a point along the view direction).
    pub camera: Camera,
    /// Width / height, when the file gives one (`aspectRatio`, or `xmag / ymag`).
    pub aspect: Option<f32>,
}

/// Where a glTF file is read from, for messages and for the files beside it.
pub(crate) struct Ctx<'a> {
    /// The file as messages show it.
    pub name: PathBuf,
    /// Where it and the files it refers to are read from.
    pub src: &'a dyn Source,
    /// The file's path within `src`.
    pub rel: String,
}

impl Ctx<'_> {
    /// A URI relative to the glTF file, as a path within `src`.
    fn beside(&self, uri: &str) -> String {
        let dir = Path::new(&self.rel).parent().unwrap_or(Path::new(""));
        dir.join(uri).to_string_lossy().into_owned()
    }
}

static OUTSIDE_URIS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Lets glTF files read buffers and images outside their own folder (`../`, absolute paths),
/// for this process: off by default, since a glTF file from a stranger could otherwise read
/// any file the user can (`--allow-outside-uris`).
pub fn allow_outside_uris(allow: bool) {
    OUTSIDE_URIS.store(allow, std::sync::atomic::Ordering::Relaxed);
}

fn outside_uris_allowed() -> bool {
    OUTSIDE_URIS.load(std::sync::atomic::Ordering::Relaxed)
}

/// Loads a glTF file from disk.
pub fn load(path: &Path) -> Result<GltfScene> {
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let file = path
        .file_name()
        .map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    load_from(&super::source::DirSource(dir), &file, None)
}

/// Loads `rel` from `src`: its default scene (or its first), or only the node named `node`
/// (with its children) when given.
pub(crate) fn load_from(src: &dyn Source, rel: &str, node: Option<&str>) -> Result<GltfScene> {
    let ctx = Ctx {
        name: src.show(rel),
        src,
        rel: rel.to_string(),
    };
    let bytes = src
        .read(rel, MAX_GLTF_FILE_BYTES, "a glTF file")
        .map_err(|source| Error::Read {
            path: ctx.name.clone(),
            source,
        })?;
    let (json, bin) = container::split(&ctx, &bytes)?;
    let doc = container::document(&ctx, json)?;
    let buffers = container::buffers(&ctx, &doc, bin)?;
    warn_skipped(&ctx, &doc);
    let roots: Vec<gltf::Node> = match node {
        Some(name) => match doc.nodes().find(|n| n.name() == Some(name)) {
            Some(n) => vec![n],
            None => {
                let names: Vec<&str> = doc.nodes().filter_map(|n| n.name()).take(12).collect();
                return Err(Error::gltf(
                    &ctx.name,
                    "/nodes",
                    format!("has no node named {name:?}; its named nodes include {names:?}"),
                ));
            }
        },
        None => match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(scene) => scene.nodes().collect(),
            None => {
                return Err(Error::gltf(
                    &ctx.name,
                    "/scenes",
                    "has no scene to render; add one that lists the root nodes",
                ))
            }
        },
    };
    let mut images = material::Images::default();
    images.prefetch(&ctx, &buffers, &doc);
    let mut walk = Walk {
        ctx: &ctx,
        buffers: &buffers,
        images,
        materials: HashMap::new(),
        meshes: HashMap::new(),
        out: GltfScene::default(),
    };
    for root in roots {
        walk.node(&root, Mat4::IDENTITY, 0)?;
    }
    if walk.out.objects.is_empty() {
        return Err(Error::gltf(
            &ctx.name,
            "",
            "has no triangles in its scene; nothing to render",
        ));
    }
    Ok(walk.out)
}

/// Skins, morph targets and animations: the rest pose is rendered, and a warning says so.
fn warn_skipped(ctx: &Ctx, doc: &gltf::Document) {
    let morphs = doc
        .meshes()
        .filter(|m| m.primitives().any(|p| p.morph_targets().next().is_some()))
        .count();
    for (n, what) in [
        (doc.skins().count(), "skins"),
        (morphs, "meshes with morph targets"),
        (doc.animations().count(), "animations"),
    ] {
        if n > 0 {
            log::warn!(
                "{}: {n} {what} skipped: pbr-gl renders the rest pose (node transforms as stored)",
                ctx.name.display()
            );
        }
    }
}

/// Deep hierarchies are fine; cycles are refused by validation, but the depth is bounded too.
const MAX_DEPTH: usize = 256;

struct Walk<'a, 'c> {
    ctx: &'a Ctx<'c>,
    buffers: &'a [Vec<u8>],
    images: material::Images,
    materials: HashMap<Option<usize>, (super::Material, material::UvChoice)>,
    meshes: HashMap<(usize, usize), Option<Arc<super::MeshData>>>,
    out: GltfScene,
}

impl Walk<'_, '_> {
    fn node(&mut self, node: &gltf::Node, parent: Mat4, depth: usize) -> Result<()> {
        let at = format!("/nodes/{}", node.index());
        if depth > MAX_DEPTH {
            return Err(Error::gltf(
                &self.ctx.name,
                at,
                format!("is nested over {MAX_DEPTH} deep (a cycle?)"),
            ));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(Error::gltf(
                &self.ctx.name,
                at,
                "its transform is not finite numbers",
            ));
        }
        let name = node
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("node {}", node.index()));
        if let Some(mesh) = node.mesh() {
            self.mesh(&mesh, &name, world)?;
        }
        if let Some(light) = node.light() {
            self.out
                .lights
                .push(convert_light(self.ctx, &light, world)?);
        }
        if let Some(camera) = node.camera() {
            self.out
                .cameras
                .push(convert_camera(self.ctx, &camera, &name, world)?);
        }
        for child in node.children() {
            self.node(&child, world, depth + 1)?;
        }
        Ok(())
    }

    fn mesh(&mut self, mesh: &gltf::Mesh, node_name: &str, world: Mat4) -> Result<()> {
        if world.determinant().abs() < 1e-20 {
            log::warn!(
                "{}: node {node_name:?} scales its mesh to nothing; skipped",
                self.ctx.name.display()
            );
            return Ok(());
        }
        // The scene's object limit, as the objects are made: a file of many nodes each
        // placing a mesh of many primitives must not allocate them all first.
        let made = self.out.objects.len() + mesh.primitives().len();
        if made > crate::scene::MAX_SCENE_OBJECTS {
            return Err(Error::gltf(
                &self.ctx.name,
                format!("/meshes/{}", mesh.index()),
                format!(
                    "placed by node {node_name:?} makes the scene's objects (primitives × the nodes placing them) {made}, over the {} a scene holds",
                    crate::scene::MAX_SCENE_OBJECTS
                ),
            ));
        }
        for prim in mesh.primitives() {
            let at = format!("/meshes/{}/primitives/{}", mesh.index(), prim.index());
            let m = prim.material();
            if !self.materials.contains_key(&m.index()) {
                let converted = material::convert(self.ctx, self.buffers, &mut self.images, &m)?;
                self.materials.insert(m.index(), converted);
            }
            let (material, uv) = self.materials[&m.index()].clone();
            let key = (mesh.index(), prim.index());
            if !self.meshes.contains_key(&key) {
                let data = primitive::convert(
                    self.ctx,
                    self.buffers,
                    &prim,
                    &at,
                    uv,
                    material.normal.is_some(),
                )?;
                self.meshes.insert(key, data.map(Arc::new));
            }
            let Some(data) = self.meshes[&key].clone() else {
                continue;
            };
            if material.uses_images() && !data.has_uvs {
                return Err(Error::gltf(
                    &self.ctx.name,
                    format!("{at}/attributes"),
                    format!(
                        "has no TEXCOORD_{} but its material has textures; add texture coordinates",
                        uv.set
                    ),
                ));
            }
            let name = match mesh.primitives().len() {
                1 => node_name.to_string(),
                _ => format!("{node_name} #{}", prim.index()),
            };
            self.out.objects.push(Object {
                name,
                mesh: data,
                material,
                transform: Transform::default(),
                placement: world,
            });
        }
        Ok(())
    }
}

/// KHR_lights_punctual → pbr-gl: position = the node's origin, direction = its −Z. Intensity
/// is taken 1:1 (candela for point and spot, lux for directional) as pbr-gl's intensity,
/// whose equations are the same (E = I / d², E = I): see docs/gltf.md.
fn convert_light(
    ctx: &Ctx,
    light: &gltf::khr_lights_punctual::Light,
    world: Mat4,
) -> Result<Light> {
    use gltf::khr_lights_punctual::Kind;
    let at = format!("/extensions/KHR_lights_punctual/lights/{}", light.index());
    let bad = |key: &str, message: String| -> Result<Light> {
        Err(Error::gltf(&ctx.name, format!("{at}/{key}"), message))
    };
    if let Some(c) = light.color().iter().find(|c| !(0.0..=1.0).contains(*c)) {
        return bad(
            "color",
            format!(
                "holds {c}; glTF gives a light's colour in 0..1 (its brightness is `intensity`)"
            ),
        );
    }
    if !(light.intensity() >= 0.0 && light.intensity() <= MAX_LIGHT_INTENSITY) {
        return bad(
            "intensity",
            format!(
                "is {}; give 0..=1e9 (candela for point and spot lights, lux for directional ones)",
                light.intensity()
            ),
        );
    }
    if let Some(r) = light.range().filter(|r| !(*r > 0.0 && r.is_finite())) {
        return bad(
            "range",
            format!("is {r}; glTF asks for a range > 0 (or none: unlimited)"),
        );
    }
    if let Kind::Spot {
        inner_cone_angle,
        outer_cone_angle,
    } = light.kind()
    {
        let half_pi = std::f32::consts::FRAC_PI_2;
        if !(0.0..=half_pi).contains(&outer_cone_angle) || outer_cone_angle == 0.0 {
            return bad(
                "spot/outerConeAngle",
                format!("is {outer_cone_angle}; glTF gives it in (0, π/2]"),
            );
        }
        if !(0.0..outer_cone_angle).contains(&inner_cone_angle) {
            return bad(
                "spot/innerConeAngle",
                format!(
                    "is {inner_cone_angle}; glTF asks for 0 ≤ inner < outer ({outer_cone_angle})"
                ),
            );
        }
    }
    let position = world.transform_point3(Vec3::ZERO);
    let direction = world
        .transform_vector3(Vec3::NEG_Z)
        .normalize_or(Vec3::NEG_Y);
    let color = Vec3::from_array(light.color());
    let mut out = match light.kind() {
        Kind::Point => Light::point(position, color, light.intensity()),
        Kind::Directional => Light::directional(direction, color, light.intensity()),
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let outer = outer_cone_angle.to_degrees();
            let capped = outer.clamp(0.01, 88.9);
            if capped != outer {
                log::warn!(
                    "{}: /extensions/KHR_lights_punctual/lights/{}: outer cone of {outer:.1}° taken as {capped:.1}° (a spot's shadow map needs < 89°)",
                    ctx.name.display(),
                    light.index()
                );
            }
            let inner = inner_cone_angle.to_degrees().clamp(0.0, capped);
            let mut s = Light::spot(position, direction, inner, capped, color, light.intensity());
            s.spot_ramp = SpotRamp::Squared;
            s
        }
    };
    if !matches!(out.kind, LightKind::Directional { .. }) {
        out.range = light.range();
    }
    Ok(out)
}

/// The brightest KHR_lights_punctual light accepted (candela or lux): ten thousand times the
/// sun's 10⁵ lux.
const MAX_LIGHT_INTENSITY: f32 = 1e9;

/// A glTF camera → pbr-gl's: the eye at the node's origin looking along its −Z, the target a
/// unit ahead (the framing sets the orbit distance later when it matters), its +Y the view's
/// up.
fn convert_camera(
    ctx: &Ctx,
    camera: &gltf::Camera,
    node_name: &str,
    world: Mat4,
) -> Result<GltfCamera> {
    let at = format!("/cameras/{}", camera.index());
    let bad = |key: &str, message: String| -> Result<GltfCamera> {
        Err(Error::gltf(&ctx.name, format!("{at}/{key}"), message))
    };
    let eye = world.transform_point3(Vec3::ZERO);
    let forward = world
        .transform_vector3(Vec3::NEG_Z)
        .normalize_or(Vec3::NEG_Z);
    let up = world.transform_vector3(Vec3::Y).normalize_or(Vec3::Y);
    let mut c = Camera {
        target: eye + forward,
        up: Some(up),
        ..Camera::default()
    };
    c.set_eye(eye);
    let aspect = match camera.projection() {
        gltf::camera::Projection::Perspective(p) => {
            let yfov = p.yfov();
            if !(yfov > 0.0 && yfov.to_degrees() < 170.0) {
                return bad(
                    "perspective/yfov",
                    format!(
                        "is {yfov} radians; give a field of view in (0, 170°) (glTF: > 0, below π)"
                    ),
                );
            }
            if !(p.znear() > 0.0 && p.znear().is_finite()) {
                return bad(
                    "perspective/znear",
                    format!("is {}; glTF asks for znear > 0", p.znear()),
                );
            }
            if let Some(far) = p.zfar().filter(|f| !(*f > p.znear() && f.is_finite())) {
                return bad(
                    "perspective/zfar",
                    format!("is {far}, not beyond znear {}; give zfar > znear, or none (an infinite far plane)", p.znear()),
                );
            }
            if let Some(a) = p.aspect_ratio().filter(|a| !(*a > 0.0 && a.is_finite())) {
                return bad(
                    "perspective/aspectRatio",
                    format!("is {a}; glTF asks for an aspect ratio > 0"),
                );
            }
            c.fov_y_deg = yfov.to_degrees();
            c.near = p.znear();
            // No zfar: glTF's infinite projection. The far plane is put beyond the scene
            // when the camera is used (Scene::use_camera).
            c.far = p.zfar().unwrap_or(f32::INFINITY);
            p.aspect_ratio()
        }
        gltf::camera::Projection::Orthographic(o) => {
            for (key, v) in [
                ("orthographic/xmag", o.xmag()),
                ("orthographic/ymag", o.ymag()),
            ] {
                if !(v != 0.0 && v.is_finite()) {
                    return bad(
                        key,
                        format!("is {v}; glTF asks for a magnification other than 0"),
                    );
                }
            }
            if !(o.znear() >= 0.0 && o.zfar() > o.znear() && o.zfar().is_finite()) {
                return bad(
                    "orthographic/zfar",
                    format!(
                        "is {} with znear {}; glTF asks for 0 ≤ znear < zfar",
                        o.zfar(),
                        o.znear()
                    ),
                );
            }
            c.ortho_half_height = Some(o.ymag().abs());
            c.near = o.znear().max(1e-6).min(o.zfar() * 1e-3);
            c.far = o.zfar();
            Some((o.xmag() / o.ymag()).abs())
        }
    };
    Ok(GltfCamera {
        name: camera.name().unwrap_or(node_name).to_string(),
        camera: c,
        aspect,
    })
}
