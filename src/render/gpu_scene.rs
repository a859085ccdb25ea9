//! A scene's meshes and maps uploaded to the GPU, ready to draw.

use super::textures::Textures;
use crate::error::{Error, Result};
use crate::gl::Framebuffer;
use crate::gl::{Gl, GpuMesh, Texture};
use crate::scene::environment::{level_count, LUT_SIDE};
use crate::scene::Scene;
use glam::{Mat3, Mat4, Vec3};
use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;

/// One object on the GPU (a clone shares its mesh and maps).
#[derive(Clone)]
pub struct GpuObject {
    /// Its mesh (shared with other objects using the same mesh).
    pub mesh: Rc<GpuMesh>,
    /// Albedo: SRGB8 (decoded by the GPU) for 8-bit images, else linear floats. Textures are
    /// shared between the objects whose maps are the same image converted the same way.
    pub albedo: Rc<Texture>,
    /// Tangent-space normal map (flat for none).
    pub normal: Rc<Texture>,
    /// Metalness, first channel.
    pub metalness: Rc<Texture>,
    /// Roughness, first channel.
    pub roughness: Rc<Texture>,
    /// Ambient occlusion, first channel (1 without a map).
    pub occlusion: Rc<Texture>,
    /// Emitted radiance, linear (`None`: the object emits nothing).
    pub emissive: Option<Rc<Texture>>,
    /// Coverage, first channel (1 without a mask); texels below `alpha_cutoff` are cut away.
    pub alpha: Rc<Texture>,
    /// What the shaders multiply each map's samples by: 1 for an image, the value for a
    /// constant (whose map is white).
    pub factors: MapFactors,
    /// 0 for opaque objects (nothing is below it).
    pub alpha_cutoff: f32,
    /// Both faces are drawn; `false`: back faces are culled in the G-buffer pass.
    pub double_sided: bool,
    /// Model matrix.
    pub model: Mat4,
    /// Inverse transpose of the model matrix's upper 3x3, for normals.
    pub normal_matrix: Mat3,
    /// World-space bounds (min, max).
    pub bounds: (Vec3, Vec3),
    /// Which winding its triangles have on screen: clockwise when the model matrix mirrors
    /// (a negative determinant), so that front faces stay front faces.
    pub front_face: crate::gl::FrontFace,
    /// Its own Blinn-Phong parameters, where given.
    pub phong: crate::scene::Phong,
    /// Whether any of its albedo, metalness, roughness and occlusion is an image, or it has a
    /// normal map; `false`: its draws need not sample them (`MATERIAL 0`, gbuffer.glsl).
    pub maps: bool,
    /// Which of its scalar maps are images: 1 its metalness or roughness (glTF packs them in
    /// one image), 2 its occlusion. A constant's white map need not be sampled
    /// (`SCALAR_MAPS`, gbuffer.glsl: the forward frame).
    pub scalar_maps: u8,
}

/// The factors of an object's maps (gbuffer.glsl's `u_*_factor`, coverage.glsl's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapFactors {
    /// Linear albedo.
    pub albedo: Vec3,
    /// Metalness.
    pub metalness: f32,
    /// Roughness.
    pub roughness: f32,
    /// Ambient occlusion.
    pub occlusion: f32,
    /// Coverage.
    pub alpha: f32,
    /// The normal map's strength: 1 with a map, 0 for the flat normal.
    pub normal: f32,
}

impl GpuObject {
    /// Binds the object's material maps and their factors by the names `gbuffer.glsl`
    /// samples them by, and its Blinn-Phong parameters by lighting.frag's names.
    pub fn bind_maps(&self, program: &crate::gl::Program) {
        set_phong(program, &self.phong);
        let f = &self.factors;
        program.texture("u_albedo", &self.albedo);
        program.texture("u_metalness", &self.metalness);
        program.texture("u_roughness", &self.roughness);
        program.texture("u_occlusion", &self.occlusion);
        program.set_vec3("u_albedo_factor", f.albedo);
        program.set_f32("u_metalness_factor", f.metalness);
        program.set_f32("u_roughness_factor", f.roughness);
        program.set_f32("u_occlusion_factor", f.occlusion);
    }

    /// Binds the normal map and its strength (the G-buffer's and the data pass's).
    pub fn bind_normal(&self, program: &crate::gl::Program) {
        program.texture("u_normal_map", &self.normal);
        program.set_f32("u_normal_strength", self.factors.normal);
    }

    /// Binds the coverage map, its factor and the cutoff by the names the geometry passes test
    /// them by.
    pub fn bind_alpha(&self, program: &crate::gl::Program) {
        program.texture("u_alpha", &self.alpha);
        program.set_f32("u_alpha_factor", self.factors.alpha);
        program.set_f32("u_alpha_cutoff", self.alpha_cutoff);
    }

    /// The culling the G-buffer pass draws the object with.
    pub fn cull(&self) -> crate::gl::Cull {
        if self.double_sided {
            crate::gl::Cull::None
        } else {
            crate::gl::Cull::Back
        }
    }

    /// The pixel rectangle `[x, y, width, height]` (GL's bottom-left origin) that holds the
    /// object's projected bounds in a `width` x `height` view, or `None` when the bounds reach
    /// behind the camera (then the whole view may be covered).
    pub fn screen_rect(&self, view_projection: &Mat4, width: u32, height: u32) -> Option<[i32; 4]> {
        let (lo, hi) = self.bounds;
        let (mut min, mut max) = (
            glam::Vec2::splat(f32::INFINITY),
            glam::Vec2::splat(f32::NEG_INFINITY),
        );
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let clip = *view_projection * corner.extend(1.0);
            if clip.w <= 1e-6 {
                return None;
            }
            let ndc = clip.truncate().truncate() / clip.w;
            min = min.min(ndc);
            max = max.max(ndc);
        }
        let size = glam::Vec2::new(width as f32, height as f32);
        // NDC → pixels, widened by a pixel for rasterization's rounding, clamped to the view.
        let lo = ((min * 0.5 + 0.5) * size - 1.0)
            .floor()
            .max(glam::Vec2::ZERO);
        let hi = ((max * 0.5 + 0.5) * size + 1.0).ceil().min(size);
        let extent = (hi - lo).max(glam::Vec2::ZERO);
        Some([lo.x as i32, lo.y as i32, extent.x as i32, extent.y as i32])
    }
}

/// Sets lighting.frag's per-object Blinn-Phong uniforms: given (w = 1) or converted.
pub(super) fn set_phong(program: &crate::gl::Program, phong: &crate::scene::Phong) {
    let given =
        |c: Option<[f32; 3]>| c.map_or(glam::Vec4::ZERO, |c| Vec3::from_array(c).extend(1.0));
    program.set_vec4("u_phong_diffuse", given(phong.diffuse));
    program.set_vec4("u_phong_specular", given(phong.specular));
    program.set_f32("u_phong_shininess", phong.shininess.unwrap_or(-1.0));
}

/// Everything of a scene that lives on the GPU, plus its bounding sphere.
pub struct GpuScene {
    /// The objects, in scene order (stencil tag = index + 1).
    pub objects: Vec<GpuObject>,
    /// Centre of the scene's bounding sphere (world space).
    pub center: Vec3,
    /// Radius of the scene's bounding sphere.
    pub radius: f32,
    /// The environment's maps, when the scene has one.
    pub environment: Option<Rc<GpuEnvironment>>,
    /// A number no other state of any upload has had: new on upload, [`GpuScene::update`]
    /// and [`GpuScene::replace_object`]. A light's shadow map drawn from this state is reused
    /// while it stands; code that changes `objects` in place calls [`GpuScene::changed`].
    pub generation: u64,
}

/// The next [`GpuScene::generation`].
fn next_generation() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl GpuScene {
    /// Marks the objects changed (after editing `objects` in place): shadow maps are drawn
    /// again.
    pub fn changed(&mut self) {
        self.generation = next_generation();
    }

    /// Whether the scene can only be drawn with the material-layer G-buffer: more objects than
    /// the stencil tells apart, or vertex colours (the paper's layout has no room for them).
    pub fn needs_material_layer(&self) -> bool {
        self.objects.len() > crate::scene::MAX_OBJECTS
            || self.objects.iter().any(|o| o.mesh.has_colors())
    }

    /// Whether some object gives its own Blinn-Phong parameters.
    pub fn has_phong_parameters(&self) -> bool {
        self.objects
            .iter()
            .any(|o| o.phong != crate::scene::Phong::default())
    }

    /// Uploads object `index` again from `o` (the same mesh, its new material and
    /// placement): the viewer's live material edits.
    pub fn replace_object(
        &mut self,
        gl: &Gl,
        index: usize,
        o: &crate::scene::Object,
    ) -> Result<()> {
        let Some(old) = self.objects.get(index) else {
            return Err(Error::Invalid {
                what: "object",
                message: format!(
                    "object {index} does not exist ({} objects)",
                    self.objects.len()
                ),
            });
        };
        let replaced = object(gl, &mut Textures::default(), o, old.mesh.clone())?;
        self.objects[index] = replaced;
        self.changed();
        Ok(())
    }

    /// Uploads every object of `scene`.
    pub fn new(gl: &Gl, scene: &Scene) -> Result<Self> {
        let start = std::time::Instant::now();
        let gpu = Self::upload(gl, scene)?;
        log::debug!(
            "upload: {} objects in {:.1} ms",
            gpu.objects.len(),
            start.elapsed().as_secs_f64() * 1e3
        );
        Ok(gpu)
    }

    /// Brings this upload of `old` up to date with `new`, uploading only what changed: an
    /// object whose mesh (the same `Arc`) and material are those of an old object (the one at
    /// its index, or any) keeps that one's GPU mesh and maps and is only moved; a mesh shared with any old object is not uploaded again. The
    /// environment is left to [`crate::Renderer::update`]. A dataset script's edit between
    /// two views costs what it changed; on an error this upload is left as it was.
    pub fn update(&mut self, gl: &Gl, old: &Scene, new: &Scene) -> Result<()> {
        let start = std::time::Instant::now();
        let mut meshes: HashMap<*const crate::scene::MeshData, Rc<GpuMesh>> = old
            .objects
            .iter()
            .zip(&self.objects)
            .map(|(o, g)| (Arc::as_ptr(&o.mesh), g.mesh.clone()))
            .collect();
        // Built aside, so that on an error this upload is left as it was.
        let mut objects = Vec::with_capacity(new.objects.len());
        let mut textures = Textures::default();
        let (mut moved, mut uploaded) = (0, 0);
        // An old object that is the same but for its placement: first the one at the same
        // index, else the first such one (objects after a removed one have moved down).
        let same = |p: &crate::scene::Object, o: &crate::scene::Object| {
            Arc::ptr_eq(&p.mesh, &o.mesh) && p.material == o.material
        };
        for (i, o) in new.objects.iter().enumerate() {
            let found = match old.objects.get(i) {
                Some(p) if same(p, o) => Some(i),
                _ => old.objects.iter().position(|p| same(p, o)),
            };
            if let Some(g) = found.and_then(|j| self.objects.get(j)) {
                let mut g = g.clone();
                Placement::of(o)?.apply(&mut g);
                objects.push(g);
                moved += 1;
                continue;
            }
            let key = Arc::as_ptr(&o.mesh);
            let mesh = match meshes.get(&key) {
                Some(m) => m.clone(),
                None => {
                    let m = Rc::new(GpuMesh::new(gl, &o.mesh.name, vertices(&o.mesh))?);
                    meshes.insert(key, m.clone());
                    m
                }
            };
            objects.push(object(gl, &mut textures, o, mesh)?);
            uploaded += 1;
        }
        self.objects = objects;
        self.changed();
        let (lo, hi) = new.bounds();
        self.center = (lo + hi) / 2.0;
        self.radius = ((hi - lo).length() / 2.0).max(1e-3);
        log::debug!(
            "update: {moved} objects moved, {uploaded} uploaded in {:.1} ms",
            start.elapsed().as_secs_f64() * 1e3
        );
        Ok(())
    }

    fn upload(gl: &Gl, scene: &Scene) -> Result<Self> {
        // Everything is new to an upload of the empty scene.
        let mut gpu = GpuScene {
            objects: Vec::new(),
            center: Vec3::ZERO,
            radius: 1e-3,
            // The environment is precomputed by its pass's programs: `Renderer::upload` adds it.
            environment: None,
            generation: next_generation(),
        };
        gpu.update(gl, &Scene::default(), scene)?;
        Ok(gpu)
    }
}

/// Uploads object `o`'s maps and placement, drawn with `mesh`.
fn object(
    gl: &Gl,
    textures: &mut Textures,
    o: &crate::scene::Object,
    mesh: Rc<GpuMesh>,
) -> Result<GpuObject> {
    let placement = Placement::of(o)?;
    let m = &o.material;
    let f = &m.factors;
    let s = f.occlusion_strength;
    let (albedo, albedo_factor) = textures.color(gl, &m.albedo, f.albedo)?;
    let (normal, normal_strength) = textures.normal(gl, m.normal.as_ref(), f.normal_scale)?;
    let (metalness, metalness_factor) = textures.scalar(gl, &m.metalness, f.metalness, 0.0)?;
    let (roughness, roughness_factor) = textures.scalar(gl, &m.roughness, f.roughness, 0.0)?;
    let (occlusion, occlusion_factor) = textures.scalar(gl, &m.occlusion, s, 1.0 - s)?;
    let opaque = crate::scene::ScalarMap::Constant(1.0);
    let coverage = m.alpha.as_ref().map_or(&opaque, |a| &a.coverage);
    let (alpha, alpha_factor) = textures.scalar(gl, coverage, 1.0, 0.0)?;
    let mut object = GpuObject {
        mesh,
        albedo,
        normal,
        metalness,
        roughness,
        occlusion,
        emissive: if m.emits() {
            Some(textures.emission(gl, &m.emissive, f.emissive)?)
        } else {
            None
        },
        alpha,
        factors: MapFactors {
            albedo: albedo_factor,
            metalness: metalness_factor,
            roughness: roughness_factor,
            occlusion: occlusion_factor,
            alpha: alpha_factor,
            normal: normal_strength,
        },
        alpha_cutoff: m.alpha.as_ref().map_or(0.0, |a| a.cutoff),
        double_sided: m.double_sided,
        model: Mat4::IDENTITY,
        normal_matrix: Mat3::IDENTITY,
        bounds: (Vec3::ZERO, Vec3::ZERO),
        front_face: crate::gl::FrontFace::Ccw,
        phong: o.material.phong,
        maps: m.samples_maps(),
        scalar_maps: m.scalar_maps(),
    };
    placement.apply(&mut object);
    Ok(object)
}

/// Where an object is: its matrices, bounds and winding, checked.
struct Placement {
    model: Mat4,
    bounds: (Vec3, Vec3),
}

impl Placement {
    fn of(o: &crate::scene::Object) -> Result<Self> {
        let model = o.model_matrix();
        let (mlo, mhi) = o.mesh.bounds();
        let mut bounds = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { mlo.x } else { mhi.x },
                if i & 2 == 0 { mlo.y } else { mhi.y },
                if i & 4 == 0 { mlo.z } else { mhi.z },
            );
            let w = model.transform_point3(c);
            bounds = (bounds.0.min(w), bounds.1.max(w));
        }
        let t = &o.transform;
        let culprit = [
            ("translate", t.translate.is_finite()),
            ("rotate", t.rotate_deg.is_finite()),
            (
                "scale",
                t.scale.is_finite() && t.scale.abs().min_element() > 1e-12,
            ),
            (
                "transform",
                model.is_finite() && model.determinant().abs() >= 1e-20,
            ),
        ]
        .into_iter()
        .find(|(_, ok)| !ok);
        if let Some((what, _)) = culprit {
            return Err(Error::Invalid {
                what: "transform",
                message: format!(
                    "object {:?}: its {what} is not finite or collapses it ({} {} {})",
                    o.name, t.translate, t.rotate_deg, t.scale
                ),
            });
        }
        Ok(Placement { model, bounds })
    }

    fn apply(&self, object: &mut GpuObject) {
        let model = self.model;
        object.model = model;
        object.normal_matrix = Mat3::from_mat4(model).inverse().transpose();
        object.bounds = self.bounds;
        object.front_face = if model.determinant() < 0.0 {
            crate::gl::FrontFace::Cw
        } else {
            crate::gl::FrontFace::Ccw
        };
    }
}

/// An environment on the GPU.
pub struct GpuEnvironment {
    pub(super) gl: Gl,
    /// The map and its mip chain (the background, the mirror, the prefilter's source).
    pub(super) map: Texture,
    pub(super) prefiltered: Texture,
    pub(super) irradiance: Texture,
    pub(super) lut: Texture,
    /// The intensity times the power of two the maps were divided by.
    pub(super) intensity: f32,
    /// That power of two.
    pub(super) scale: f32,
    /// The sun, lit apart (irradiance 0 without one).
    pub(super) sun: GpuSun,
    pub(super) rotation: f32,
    /// What the background shows where no object is: the map (`Some(-1)`), a prefiltered
    /// level of it (`Some(roughness)`), or the ambient colour (`None`).
    pub(super) background_level: Option<f32>,
    /// Keep the flat ambient term too.
    pub keep_ambient: bool,
    pub(super) specular_occlusion: bool,
    pub(super) energy_compensation: bool,
}

/// The map's sun as the pass's uniforms take it.
#[derive(Clone, Copy, Debug)]
pub struct GpuSun {
    /// Unit, in the world (the environment's rotation applied).
    pub(super) direction: Vec3,
    /// In the maps' units (divided by their scale).
    pub(super) irradiance: Vec3,
    /// Angular radius, radians.
    pub(super) radius: f32,
}

impl GpuEnvironment {
    /// Prefiltered level `level` read back: RGBA per texel, rows top-down (v = 0 first), as
    /// [`EnvImage`](crate::scene::environment::EnvImage) holds them, in the map's units.
    pub fn read_prefiltered(&self, level: u32) -> Result<Vec<[f32; 4]>> {
        self.read_level(&self.prefiltered, level)
    }

    /// The irradiance map read back, as [`Self::read_prefiltered`].
    pub fn read_irradiance(&self) -> Result<Vec<[f32; 4]>> {
        self.read_level(&self.irradiance, 0)
    }

    fn read_level(&self, texture: &Texture, level: u32) -> Result<Vec<[f32; 4]>> {
        let fb = Framebuffer::color_level(&self.gl, texture, level)?;
        let mut out = vec![[0f32; 4]; (fb.width() * fb.height()) as usize];
        fb.read(
            0,
            glow::RGBA,
            glow::FLOAT,
            bytemuck::cast_slice_mut(&mut out),
        );
        let scale = self.scale;
        Ok(out
            .into_iter()
            .map(|t| [t[0] * scale, t[1] * scale, t[2] * scale, t[3]])
            .collect())
    }

    /// The number of prefiltered levels.
    pub fn levels(&self) -> u32 {
        level_count(self.map.width())
    }

    /// The split-sum table read back, n·v across, roughness down (as `split_sum_table`).
    pub fn read_lut(&self) -> Result<Vec<[f32; 2]>> {
        let fb = Framebuffer::new(&self.gl, &[&self.lut], None)?;
        let mut out = vec![[0f32; 2]; LUT_SIDE * LUT_SIDE];
        fb.read(0, glow::RG, glow::FLOAT, bytemuck::cast_slice_mut(&mut out));
        Ok(out)
    }
}

/// A mesh's attribute and index slices, for upload.
fn vertices(m: &crate::scene::MeshData) -> crate::gl::Vertices<'_> {
    crate::gl::Vertices {
        positions: &m.positions,
        normals: &m.normals,
        uvs: &m.uvs,
        tangents: &m.tangents,
        colors: &m.colors,
        indices: &m.indices,
    }
}
