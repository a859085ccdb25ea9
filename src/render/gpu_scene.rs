//! A scene's meshes and maps uploaded to the GPU, ready to draw.

use crate::error::{Error, Result};
use crate::gl::{Blend, DrawState, Gl, GpuMesh, StencilTest, Texture, TextureDesc};
use crate::scene::{ColorMap, ImageData, Pixels, ScalarMap, Scene};
use glam::{Mat3, Mat4, Vec3};
use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;

/// One object on the GPU.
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
}

impl GpuObject {
    /// Binds the object's material maps by the names `gbuffer.glsl` samples them by, and its
    /// Blinn-Phong parameters by lighting.frag's names.
    pub fn bind_maps(&self, program: &crate::gl::Program) {
        set_phong(program, &self.phong);
        program.texture("u_albedo", &self.albedo);
        program.texture("u_metalness", &self.metalness);
        program.texture("u_roughness", &self.roughness);
        program.texture("u_occlusion", &self.occlusion);
    }

    /// Binds the coverage map and cutoff by the names the geometry passes test them by.
    pub fn bind_alpha(&self, program: &crate::gl::Program) {
        program.texture("u_alpha", &self.alpha);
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
fn set_phong(program: &crate::gl::Program, phong: &crate::scene::Phong) {
    let given =
        |c: Option<[f32; 3]>| c.map_or(glam::Vec4::ZERO, |c| Vec3::from_array(c).extend(1.0));
    program.set_vec4("u_phong_diffuse", given(phong.diffuse));
    program.set_vec4("u_phong_specular", given(phong.specular));
    program.set_f32("u_phong_shininess", phong.shininess.unwrap_or(-1.0));
}

/// A fullscreen program drawn once per object, on that object's pixels only: the stencil equal
/// to its tag from the G-buffer pass (the hardware rejects the other pixels before the fragment
/// shader runs), scissored to its screen rectangle, with its maps bound — so several objects,
/// each with its own maps, share the paper's two-layer G-buffer. With the material layer the
/// maps are in the G-buffer already, and one draw covers every object.
pub struct ObjectDraws<'a> {
    /// The scene.
    pub scene: &'a GpuScene,
    /// Its G-buffer.
    pub gbuffer: &'a super::gbuffer::GBuffer,
    /// The camera's view-projection, for the scissor rectangles.
    pub view_projection: Mat4,
    /// The camera's view matrix (world → view).
    pub view: Mat4,
    /// The fullscreen triangle.
    pub quad: &'a crate::gl::FullscreenTriangle,
    /// Scissor each draw to its object's rectangle (on by default; off only to measure: the
    /// stencil test alone still makes the rasterizer visit every pixel of the view for every
    /// object, ~0.25 ms per draw at 512² on llvmpipe, see docs/frame.md).
    pub scissor: bool,
}

impl ObjectDraws<'_> {
    /// Draws the bound `program` over every object's pixels with `blend`.
    pub fn draw(&self, gl: &glow::Context, program: &crate::gl::Program, blend: Blend) {
        if self.gbuffer.layer_c.is_some() {
            // One draw for every object: per-object Phong parameters cannot apply (a Phong
            // frame with this layout refuses them, `Renderer::draw`).
            set_phong(program, &crate::scene::Phong::default());
            DrawState {
                blend,
                stencil: StencilTest::Covered,
                ..Default::default()
            }
            .apply(gl);
            self.quad.draw();
            return;
        }
        let (w, h) = (self.gbuffer.layer_a.width(), self.gbuffer.layer_a.height());
        for (i, object) in self.scene.objects.iter().enumerate() {
            DrawState {
                blend,
                stencil: StencilTest::Equal(i as u8 + 1),
                scissor: if self.scissor {
                    object.screen_rect(&self.view_projection, w, h)
                } else {
                    None
                },
                ..Default::default()
            }
            .apply(gl);
            object.bind_maps(program);
            self.quad.draw();
        }
    }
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
    pub environment: Option<Rc<super::environment::GpuEnvironment>>,
}

impl GpuScene {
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

    fn upload(gl: &Gl, scene: &Scene) -> Result<Self> {
        let mut meshes: HashMap<*const crate::scene::MeshData, Rc<GpuMesh>> = HashMap::new();
        let mut objects = Vec::with_capacity(scene.objects.len());
        let mut textures = Textures::default();
        for o in &scene.objects {
            let key = Arc::as_ptr(&o.mesh);
            let mesh = match meshes.get(&key) {
                Some(m) => m.clone(),
                None => {
                    let m = Rc::new(GpuMesh::new(gl, &o.mesh.name, o.mesh.vertices())?);
                    meshes.insert(key, m.clone());
                    m
                }
            };
            objects.push(object(gl, &mut textures, o, mesh)?);
        }
        let (lo, hi) = scene.bounds();
        let center = (lo + hi) / 2.0;
        let radius = ((hi - lo).length() / 2.0).max(1e-3);
        // The environment is precomputed by its pass's programs: `Renderer::upload` adds it.
        Ok(GpuScene {
            objects,
            center,
            radius,
            environment: None,
        })
    }
}

/// Uploads object `o`'s maps and placement, drawn with `mesh`.
fn object(
    gl: &Gl,
    textures: &mut Textures,
    o: &crate::scene::Object,
    mesh: Rc<GpuMesh>,
) -> Result<GpuObject> {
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
    let m = &o.material;
    let f = &m.factors;
    let s = f.occlusion_strength;
    Ok(GpuObject {
        mesh,
        albedo: textures.color(gl, &m.albedo, f.albedo)?,
        normal: match &m.normal {
            None => constant(gl, glow::RGBA32F, glow::RGBA, &[0.5, 0.5, 1.0, 1.0])?,
            Some(img) => textures.image(gl, img, Map::Normal(f.normal_scale))?,
        },
        metalness: textures.scalar(gl, &m.metalness, f.metalness, 0.0)?,
        roughness: textures.scalar(gl, &m.roughness, f.roughness, 0.0)?,
        occlusion: textures.scalar(gl, &m.occlusion, s, 1.0 - s)?,
        emissive: if m.emits() {
            Some(textures.color(gl, &m.emissive, f.emissive)?)
        } else {
            None
        },
        alpha: match &m.alpha {
            Some(a) => textures.scalar(gl, &a.coverage, 1.0, 0.0)?,
            None => constant(gl, glow::R32F, glow::RED, &[1.0])?,
        },
        alpha_cutoff: m.alpha.as_ref().map_or(0.0, |a| a.cutoff),
        double_sided: m.double_sided,
        model,
        normal_matrix: Mat3::from_mat4(model).inverse().transpose(),
        bounds,
        front_face: if model.determinant() < 0.0 {
            crate::gl::FrontFace::Cw
        } else {
            crate::gl::FrontFace::Ccw
        },
        phong: o.material.phong,
    })
}

/// Textures made from images, each made once per (image, conversion, sampler): the primitives
/// of a glTF file that share an image share its texture.
#[derive(Default)]
pub(crate) struct Textures {
    made: HashMap<(*const Pixels, [u32; 4], crate::scene::Sampling), Rc<Texture>>,
}

/// A 1x1 float texture holding a constant: exact, unfiltered values in the shader.
fn constant(gl: &Gl, internal: u32, format: u32, value: &[f32]) -> Result<Rc<Texture>> {
    let mut desc = TextureDesc::target(internal, format, glow::FLOAT, 1, 1);
    desc.wrap = glow::REPEAT;
    Ok(Rc::new(Texture::new(
        gl,
        desc,
        Some(bytemuck::cast_slice(value)),
    )?))
}

impl Textures {
    /// A scalar map, each value `v` uploaded as `a · v + b` (glTF's factors and strengths).
    fn scalar(&mut self, gl: &Gl, map: &ScalarMap, a: f32, b: f32) -> Result<Rc<Texture>> {
        match map {
            ScalarMap::Constant(v) => constant(gl, glow::R32F, glow::RED, &[a * v + b]),
            ScalarMap::Image(img) => self.image(gl, img, Map::Scalar(a, b)),
        }
    }

    /// A colour map (sRGB-encoded when an image) times a linear `factor`.
    fn color(&mut self, gl: &Gl, map: &ColorMap, factor: [f32; 3]) -> Result<Rc<Texture>> {
        match map {
            ColorMap::Constant(c) => {
                let c: [f32; 3] = std::array::from_fn(|k| c[k] * factor[k]);
                constant(gl, glow::RGBA32F, glow::RGBA, &[c[0], c[1], c[2], 1.0])
            }
            ColorMap::Image(img) => self.image(gl, img, Map::Srgb(factor)),
        }
    }

    /// The texture of `img` converted as `map` says, uploaded the first time it is asked for.
    fn image(&mut self, gl: &Gl, img: &ImageData, map: Map) -> Result<Rc<Texture>> {
        let key = (Arc::as_ptr(&img.pixels), map.key(), img.sampling);
        if let Some(t) = self.made.get(&key) {
            return Ok(t.clone());
        }
        let t = Rc::new(upload(gl, img, map)?);
        self.made.insert(key, t.clone());
        Ok(t)
    }
}

/// What an image holds, and how its values are changed on the way up.
#[derive(Clone, Copy, PartialEq)]
enum Map {
    /// sRGB-encoded colour, decoded to linear and multiplied per channel.
    Srgb([f32; 3]),
    /// A tangent-space normal map; x and y scaled by this, renormalised.
    Normal(f32),
    /// One channel, uploaded as `a · v + b`.
    Scalar(f32, f32),
}

impl Map {
    /// The conversion as bits, for [`Textures`]' key.
    fn key(self) -> [u32; 4] {
        match self {
            Map::Srgb([r, g, b]) => [0, r.to_bits(), g.to_bits(), b.to_bits()],
            Map::Normal(s) => [1, s.to_bits(), 0, 0],
            Map::Scalar(a, b) => [2, a.to_bits(), b.to_bits(), 0],
        }
    }
}

/// Uploads an image with mipmaps, sampled as its [`crate::scene::Sampling`] says (trilinear and
/// repeating unless a glTF sampler says otherwise). 8-bit images stay 8-bit on the GPU (SRGB8
/// for colour, RGB8 and R8 for the rest), their factors applied to the bytes; 16-bit ones, and
/// factors that leave 0..1, go up as half floats.
fn upload(gl: &Gl, img: &ImageData, map: Map) -> Result<Texture> {
    let start = std::time::Instant::now();
    let texture = match (map, img.pixels.as_ref()) {
        (Map::Srgb(f), Pixels::Rgb8(p)) if f.iter().all(|v| (0.0..=1.0).contains(v)) => {
            upload_bytes(gl, img, &scaled_srgb8(p, f), glow::SRGB8)
        }
        (Map::Srgb(f), _) => upload_scaled_srgb(gl, img, f),
        (Map::Normal(scale), Pixels::Rgb8(p)) => {
            let bytes = if scale == 1.0 {
                std::borrow::Cow::Borrowed(p)
            } else {
                std::borrow::Cow::Owned(scaled_normal8(p, scale))
            };
            upload_bytes(gl, img, &bytes, glow::RGB8)
        }
        (Map::Normal(scale), _) if scale != 1.0 => upload_scaled_normal(gl, img, scale),
        (Map::Scalar(a, b), Pixels::R8(p))
            if (0.0..=1.0).contains(&b) && (0.0..=1.0).contains(&(a + b)) =>
        {
            let bytes = if (a, b) == (1.0, 0.0) {
                std::borrow::Cow::Borrowed(p)
            } else {
                let lut: Vec<u8> = (0..=255)
                    .map(|v| {
                        ((a * v as f32 / 255.0 + b) * 255.0)
                            .round()
                            .clamp(0.0, 255.0) as u8
                    })
                    .collect();
                std::borrow::Cow::Owned(p.iter().map(|&v| lut[v as usize]).collect())
            };
            upload_bytes(gl, img, &bytes, glow::R8)
        }
        (Map::Scalar(a, b), _) if (a, b) != (1.0, 0.0) => upload_affine(gl, img, a, b),
        _ => upload_image(gl, img),
    }
    .map_err(|e| Error::image(&img.name, format!("cannot be uploaded: {e}")))?;
    apply_sampling(&texture, &img.sampling);
    log::trace!(
        "map {} ({}x{}) uploaded in {:.1} ms",
        img.name.display(),
        img.width,
        img.height,
        start.elapsed().as_secs_f64() * 1e3
    );
    Ok(texture)
}

/// sRGB bytes times a linear factor in 0..1, encoded back to the nearest sRGB byte.
fn scaled_srgb8(p: &[u8], f: [f32; 3]) -> std::borrow::Cow<'_, [u8]> {
    if f == [1.0; 3] {
        return std::borrow::Cow::Borrowed(p);
    }
    let luts: [Vec<u8>; 3] = std::array::from_fn(|k| {
        (0..=255)
            .map(|b| {
                let lin = crate::color::srgb_to_linear(b as f64 / 255.0) * f[k] as f64;
                (crate::color::linear_to_srgb(lin) * 255.0).round() as u8
            })
            .collect()
    });
    std::borrow::Cow::Owned(
        p.iter()
            .enumerate()
            .map(|(i, &b)| luts[i % 3][b as usize])
            .collect(),
    )
}

/// An 8-bit normal map with x and y scaled, renormalised, encoded back to bytes.
fn scaled_normal8(p: &[u8], scale: f32) -> Vec<u8> {
    let mut out = Vec::with_capacity(p.len());
    for c in p.chunks_exact(3) {
        let m = Vec3::new(
            (c[0] as f32 / 255.0 * 2.0 - 1.0) * scale,
            (c[1] as f32 / 255.0 * 2.0 - 1.0) * scale,
            c[2] as f32 / 255.0 * 2.0 - 1.0,
        );
        let m = m.try_normalize().unwrap_or(Vec3::Z) * 0.5 + 0.5;
        out.extend(
            m.to_array()
                .map(|v| (v * 255.0).round().clamp(0.0, 255.0) as u8),
        );
    }
    out
}

/// Uploads 8-bit texels (rows top-down, as `img`'s) as `internal` (SRGB8, RGB8 or R8), with
/// mip levels box-filtered on the CPU (in linear light for SRGB8).
fn upload_bytes(gl: &Gl, img: &ImageData, bytes: &[u8], internal: u32) -> Result<Texture> {
    let (format, n) = if internal == glow::R8 {
        (glow::RED, 1)
    } else {
        (glow::RGB, 3)
    };
    Texture::new(
        gl,
        mipmapped(img, internal, format, glow::UNSIGNED_BYTE),
        Some(&crate::gl::flip_rows(bytes, img.width as usize * n)),
    )
}

/// A trilinear, repeating, mipmapped texture of `img`'s size.
fn mipmapped(img: &ImageData, internal: u32, format: u32, ty: u32) -> TextureDesc {
    TextureDesc {
        internal_format: internal,
        width: img.width,
        height: img.height,
        format,
        ty,
        mipmaps: true,
        filter: glow::LINEAR,
        wrap: glow::REPEAT,
    }
}

fn apply_sampling(texture: &Texture, s: &crate::scene::Sampling) {
    use crate::scene::Wrap;
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => glow::REPEAT,
        Wrap::ClampToEdge => glow::CLAMP_TO_EDGE,
        Wrap::MirroredRepeat => glow::MIRRORED_REPEAT,
    };
    let min = match (s.min_linear, s.min_mipmaps) {
        (false, None) => glow::NEAREST,
        (true, None) => glow::LINEAR,
        (false, Some(false)) => glow::NEAREST_MIPMAP_NEAREST,
        (true, Some(false)) => glow::LINEAR_MIPMAP_NEAREST,
        (false, Some(true)) => glow::NEAREST_MIPMAP_LINEAR,
        (true, Some(true)) => glow::LINEAR_MIPMAP_LINEAR,
    };
    let mag = if s.mag_linear {
        glow::LINEAR
    } else {
        glow::NEAREST
    };
    texture.set_sampling(min, mag, wrap(s.wrap_u), wrap(s.wrap_v));
}

/// The image's values as floats in 0..1 (rows top-down), with its channel count.
fn unit_floats(img: &ImageData) -> (Vec<f32>, usize) {
    match img.pixels.as_ref() {
        Pixels::R8(p) => (p.iter().map(|&v| v as f32 / 255.0).collect(), 1),
        Pixels::R16(p) => (p.iter().map(|&v| v as f32 / 65535.0).collect(), 1),
        Pixels::Rgb8(p) => (p.iter().map(|&v| v as f32 / 255.0).collect(), 3),
        Pixels::Rgb16(p) => (p.iter().map(|&v| v as f32 / 65535.0).collect(), 3),
    }
}

/// Uploads float values (rows top-down, `n` channels) as a half-float mipmapped texture.
fn upload_floats(gl: &Gl, img: &ImageData, values: &[f32], n: usize) -> Result<Texture> {
    let (internal, format) = if n == 1 {
        (glow::R16F, glow::RED)
    } else {
        (glow::RGB16F, glow::RGB)
    };
    let flipped = crate::gl::flip_rows(values, img.width as usize * n);
    Texture::new(
        gl,
        mipmapped(img, internal, format, glow::FLOAT),
        Some(bytemuck::cast_slice(&flipped)),
    )
}

fn upload_scaled_srgb(gl: &Gl, img: &ImageData, f: [f32; 3]) -> Result<Texture> {
    let (v, n) = unit_floats(img);
    let lin: Vec<f32> = v
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            crate::color::srgb_to_linear(x as f64) as f32 * f[if n == 3 { i % 3 } else { 0 }]
        })
        .collect();
    upload_floats(gl, img, &lin, n)
}

fn upload_scaled_normal(gl: &Gl, img: &ImageData, scale: f32) -> Result<Texture> {
    let (v, n) = unit_floats(img);
    if n != 3 {
        return upload_image(gl, img);
    }
    let mut out = Vec::with_capacity(v.len());
    for c in v.chunks_exact(3) {
        let m = Vec3::new(
            (c[0] * 2.0 - 1.0) * scale,
            (c[1] * 2.0 - 1.0) * scale,
            c[2] * 2.0 - 1.0,
        );
        let m = m.try_normalize().unwrap_or(Vec3::Z);
        out.extend((m * 0.5 + 0.5).to_array());
    }
    upload_floats(gl, img, &out, 3)
}

fn upload_affine(gl: &Gl, img: &ImageData, a: f32, b: f32) -> Result<Texture> {
    let (v, n) = unit_floats(img);
    let out: Vec<f32> = v.iter().map(|&x| a * x + b).collect();
    upload_floats(gl, img, &out, n)
}

/// An image's values as they are: 8-bit as bytes, 16-bit as 16-bit unorm. (16-bit colour never
/// comes here: no 16-bit sRGB format exists, so it is decoded on the CPU into floats.)
fn upload_image(gl: &Gl, img: &ImageData) -> Result<Texture> {
    let w = img.width as usize;
    match img.pixels.as_ref() {
        Pixels::Rgb8(p) => upload_bytes(gl, img, p, glow::RGB8),
        Pixels::R8(p) => upload_bytes(gl, img, p, glow::R8),
        Pixels::Rgb16(p) => Texture::new(
            gl,
            mipmapped(img, glow::RGB16, glow::RGB, glow::UNSIGNED_SHORT),
            Some(bytemuck::cast_slice(&crate::gl::flip_rows(p, w * 3))),
        ),
        Pixels::R16(p) => Texture::new(
            gl,
            mipmapped(img, glow::R16, glow::RED, glow::UNSIGNED_SHORT),
            Some(bytemuck::cast_slice(&crate::gl::flip_rows(p, w))),
        ),
    }
}
