//! What passes share, so that they import this and never each other: the G-buffer's targets
//! (read through `gbuffer.glsl`), the per-object fullscreen draws, the SSAO result as the
//! passes it darkens read it (`ssao_sample.glsl`), the colour targets of the post passes and
//! the fused frame (8-bit, supersampled or multisampled), and the environment as the passes
//! that light by it read it (`environment.glsl`). Each is made by one pass (the G-buffer pass,
//! SSAO) and read by others. Beneath it lies the uploaded scene (`gpu_scene.rs`), which holds
//! the environment as its pass precomputed it.

use super::GpuScene;
use crate::error::Result;
use crate::gl::{Blend, DrawState, Framebuffer, Gl, StencilTest, Texture, TextureDesc};
use crate::scene::GBufferLayout;
use glam::Mat4;

// ---- The G-buffer (gbuffer.glsl) ---------------------------------------------------------

/// The G-buffer targets: layer a = (position.xyz, normal.x), layer b = (normal.yz, uv),
/// and a depth-stencil texture (the stencil holds object index + 1; 0 is background).
pub struct GBuffer {
    /// RGBA32F: position.xyz, normal.x.
    pub layer_a: Texture,
    /// RGBA32F: normal.y, normal.z, uv.x, uv.y.
    pub layer_b: Texture,
    /// DEPTH24_STENCIL8, shared with the luminance buffer for stencil-tested lighting.
    pub depth_stencil: Texture,
    /// RGBA16F: albedo, occlusion — only in the material-layer variant (then layer b holds
    /// normal.y, normal.z, roughness, metalness instead of the uv).
    pub layer_c: Option<Texture>,
    /// Unique for each allocation, so that passes sharing these targets notice a new G-buffer
    /// (GL may hand a new texture an old texture's name).
    pub generation: u64,
    framebuffer: Framebuffer,
}

static GENERATION: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl GBuffer {
    pub(super) fn new(gl: &Gl, width: u32, height: u32, layout: GBufferLayout) -> Result<Self> {
        Self::allocate(gl, width, height, layout).map_err(|e| match e {
            crate::Error::Gl(m) => crate::Error::Gl(format!(
                "the G-buffer at {width}x{height} ({} MiB with the luminance buffer): {m}; \
                 render smaller (--width, --height) or with less supersampling (--aa)",
                (width as u64 * height as u64 * 52).div_ceil(1 << 20)
            )),
            other => other,
        })
    }

    fn allocate(gl: &Gl, width: u32, height: u32, layout: GBufferLayout) -> Result<Self> {
        let layer = || {
            Texture::new(
                gl,
                TextureDesc::target(glow::RGBA32F, glow::RGBA, glow::FLOAT, width, height),
                None,
            )
        };
        let layer_a = layer()?;
        let layer_b = layer()?;
        let depth_stencil = Texture::new(
            gl,
            TextureDesc::target(
                glow::DEPTH24_STENCIL8,
                glow::DEPTH_STENCIL,
                glow::UNSIGNED_INT_24_8,
                width,
                height,
            ),
            None,
        )?;
        let layer_c = if layout == GBufferLayout::MaterialLayer {
            Some(Texture::new(
                gl,
                TextureDesc::target(glow::RGBA16F, glow::RGBA, glow::FLOAT, width, height),
                None,
            )?)
        } else {
            None
        };
        let mut colors = vec![&layer_a, &layer_b];
        colors.extend(layer_c.as_ref());
        let framebuffer = Framebuffer::new(
            gl,
            &colors,
            Some((&depth_stencil, glow::DEPTH_STENCIL_ATTACHMENT)),
        )?;
        Ok(GBuffer {
            layer_a,
            layer_b,
            depth_stencil,
            layer_c,
            generation: GENERATION.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            framebuffer,
        })
    }

    /// The framebuffer, for reading layers back.
    pub fn framebuffer(&self) -> &Framebuffer {
        &self.framebuffer
    }

    /// Which layout these targets have.
    pub fn layout(&self) -> GBufferLayout {
        if self.layer_c.is_some() {
            GBufferLayout::MaterialLayer
        } else {
            GBufferLayout::Paper
        }
    }

    /// Binds the layers by the names `gbuffer.glsl` reads them by, and tells it the layout.
    pub fn bind(&self, program: &crate::gl::Program) {
        program.texture("u_layer_a", &self.layer_a);
        program.texture("u_layer_b", &self.layer_b);
        if let Some(c) = &self.layer_c {
            program.texture("u_layer_c", c);
        }
        program.set_i32("u_material_layer", self.layer_c.is_some() as i32);
    }
}

// ---- Per-object fullscreen draws -------------------------------------------------------

/// A fullscreen program drawn once per object, on that object's pixels only: the stencil equal
/// to its tag from the G-buffer pass (the hardware rejects the other pixels before the fragment
/// shader runs), scissored to its screen rectangle, with its maps bound — so several objects,
/// each with its own maps, share the paper's two-layer G-buffer. With the material layer the
/// maps are in the G-buffer already, and one draw covers every object.
pub struct ObjectDraws<'a> {
    /// The scene.
    pub scene: &'a GpuScene,
    /// Its G-buffer.
    pub gbuffer: &'a GBuffer,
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
    /// The rectangle `[x, y, width, height]` (GL's origin) that holds every object's projected
    /// bounds in a `width` x `height` view ([`super::GpuObject::screen_rect`]'s union; empty
    /// for no object), or `None` when one reaches behind the camera (any pixel may be covered).
    pub fn screen_rect(&self, width: u32, height: u32) -> Option<[i32; 4]> {
        let mut union: Option<[i32; 4]> = None; // x0, y0, x1, y1
        for o in &self.scene.objects {
            let [x, y, w, h] = o.screen_rect(&self.view_projection, width, height)?;
            let [x0, y0, x1, y1] = union.unwrap_or([x, y, x + w, y + h]);
            union = Some([x0.min(x), y0.min(y), x1.max(x + w), y1.max(y + h)]);
        }
        let [x0, y0, x1, y1] = union.unwrap_or([0; 4]);
        Some([x0, y0, x1 - x0, y1 - y0])
    }

    /// Draws the bound `program` over every object's pixels with `blend`.
    pub fn draw(&self, gl: &glow::Context, program: &crate::gl::Program, blend: Blend) {
        self.draw_srgb(gl, program, blend, false);
    }

    /// As [`ObjectDraws::draw`], into an 8-bit target that encodes sRGB itself when `srgb`
    /// (the fused frame's).
    pub fn draw_srgb(
        &self,
        gl: &glow::Context,
        program: &crate::gl::Program,
        blend: Blend,
        srgb: bool,
    ) {
        self.draw_srgb_where(gl, program, blend, srgb, &|_| true);
    }

    /// Calls `draw(material, keep)` for each group of objects there is, `material` the value
    /// of [`MATERIAL`] its draw compiles and `keep` telling the group's objects: 0 for the
    /// objects without image maps ([`super::GpuObject::maps`]), 1 for the others; with the
    /// material layer one group, 2, which draws every object at once (its maps sampled already).
    pub fn by_material(
        &self,
        mut draw: impl FnMut(i32, &dyn Fn(&super::GpuObject) -> bool) -> crate::error::Result<()>,
    ) -> crate::error::Result<()> {
        if self.gbuffer.layer_c.is_some() {
            return draw(2, &|_| true);
        }
        for sampled in [false, true] {
            let keep = |o: &super::GpuObject| o.maps == sampled;
            if self.scene.objects.iter().any(keep) {
                draw(i32::from(sampled), &keep)?;
            }
        }
        Ok(())
    }

    /// As [`ObjectDraws::draw_srgb`], over the pixels of the objects `keep` keeps (all of
    /// them with the material layer, which draws every object at once).
    pub fn draw_srgb_where(
        &self,
        gl: &glow::Context,
        program: &crate::gl::Program,
        blend: Blend,
        srgb: bool,
        keep: &dyn Fn(&super::GpuObject) -> bool,
    ) {
        if self.gbuffer.layer_c.is_some() {
            // One draw for every object: per-object Phong parameters cannot apply (a Phong
            // frame with this layout refuses them, `Renderer::draw`).
            super::gpu_scene::set_phong(program, &crate::scene::Phong::default());
            DrawState {
                blend,
                stencil: StencilTest::Covered,
                srgb_write: srgb,
                ..Default::default()
            }
            .apply(gl);
            self.quad.draw();
            return;
        }
        let (w, h) = (self.gbuffer.layer_a.width(), self.gbuffer.layer_a.height());
        for (i, object) in self.scene.objects.iter().enumerate() {
            if !keep(object) {
                continue;
            }
            DrawState {
                blend,
                srgb_write: srgb,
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

/// Where a draw over the G-buffer takes its material from (gbuffer.glsl's `MATERIAL`, compiled
/// in): 0 the factors alone (no image maps), 1 the maps through the uv, 2 the material layer.
pub const MATERIAL: super::Define = super::Define {
    name: "MATERIAL",
    values: &[0, 1, 2],
};

// ---- The objects' own triangles (gbuffer.vert): shared/meshes.rs ------------------------

mod meshes;
mod rays;
pub use meshes::{by_mesh_group, draw_meshes, front_to_back, MeshGroup, SCALAR_MAPS};
pub use rays::{background_upsampling, view_rays};

// ---- The SSAO result (ssao_sample.glsl) ---------------------------------------------------

/// Whether a pass's program reads the SSAO result (`SSAO 1`, ssao_sample.glsl), bound by
/// [`bind_ao`].
pub const SSAO: super::Define = super::Define::flag("SSAO");

/// Binds the SSAO pass's result (its texture and radius; `None` when it did not run) by the
/// names `ssao_sample.glsl` reads it by, for the passes it darkens (their programs compiled with
/// `SSAO 1`).
pub fn bind_ao(p: &crate::gl::Program, ssao: Option<(&Texture, f32)>, view: &glam::Mat4) {
    if let Some((t, radius)) = ssao {
        p.texture("u_ssao", t);
        p.set_f32("u_ssao_radius", radius);
        p.set_mat4("u_view", view);
    }
}

// ---- The tone mappers (tonemap.glsl) -----------------------------------------------------

/// The `OPERATOR` define of the programs that include tonemap.glsl: one variant a tone mapper.
pub const OPERATOR: super::Define = super::Define {
    name: "OPERATOR",
    values: &[0, 1, 2, 3, 4, 5],
};

/// `tone_mapper`'s number in tonemap.glsl (`OPERATOR`), for the programs that include it.
pub fn operator(tone_mapper: crate::scene::ToneMapper) -> i32 {
    use crate::scene::ToneMapper as T;
    match tone_mapper {
        T::Paper => 0,
        T::Reinhard => 1,
        T::Aces => 2,
        T::PbrNeutral => 3,
        T::Agx => 4,
        T::Linear => 5,
    }
}

/// The `u_inv_gamma` of `gamma`: 1/gamma, or 1 where an sRGB target encodes itself.
pub fn inv_gamma(gamma: crate::scene::Gamma) -> f32 {
    match gamma {
        crate::scene::Gamma::Power(g) => 1.0 / g,
        crate::scene::Gamma::Srgb => 1.0,
    }
}

/// Whether tonemap.glsl's `gamma_encoded` raises to `u_inv_gamma` (1) or writes the value as
/// it is (0), compiled in: for the programs that include it.
pub const GAMMA_POWER: super::Define = super::Define::flag("GAMMA_POWER");

/// [`GAMMA_POWER`]'s value for a draw encoding with `inv_gamma`: none for a power of 1 (an
/// sRGB target, samples a resolve encodes), which llvmpipe would compute as exp2(log2 c).
pub fn gamma_power(inv_gamma: f32) -> i32 {
    i32::from(inv_gamma != 1.0)
}

/// The sample count a multisampled frame's resolve is compiled with (`SAMPLES`: its loop
/// unrolled), of [`crate::scene::Antialiasing::multisamples`]' counts past 1.
pub const MULTISAMPLES: super::Define = super::Define {
    name: "SAMPLES",
    values: &[4],
};

/// `SAMPLES` of a program that draws into the image (or into the samples): none.
pub const NO_SAMPLES: super::Define = super::Define {
    name: "SAMPLES",
    values: &[0],
};

// ---- The post chain ----------------------------------------------------------------------

/// What a post pass draws with: each takes the image before it and returns its own (or the
/// same image, when it is off), so that the chain in `frame` reads `img = pass.draw(&post, img)`.
pub struct Post<'a> {
    /// The programs.
    pub programs: &'a super::Programs,
    /// The fullscreen triangle.
    pub quad: &'a crate::gl::FullscreenTriangle,
    /// The frame's settings.
    pub settings: &'a crate::scene::RenderSettings,
}

/// An 8-bit colour target (RGBA8, or SRGB8_ALPHA8 written through `GL_FRAMEBUFFER_SRGB`),
/// bilinear for a following pass's half-texel samples: the tone map's and FXAA's.
pub struct Target {
    /// Its colour (with [`Holds::Multisamples`] a multisampled texture).
    pub(super) color: Texture,
    /// The framebuffer over `color`.
    pub(super) framebuffer: Framebuffer,
    pub(super) srgb: bool,
    pub(super) holds: Holds,
    /// With [`Holds::Multisamples`]: its depth and stencil, a sample each (held, not read:
    /// the framebuffer draws with it).
    pub(super) _depth_stencil: Option<crate::gl::Renderbuffer>,
}

/// What a [`Target`] holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holds {
    /// The 8-bit image.
    Image,
    /// A supersampled fused frame's display values before gamma (RGBA16F), k × k samples a
    /// pixel, which the tone-map pass's resolve averages and encodes.
    Samples(u32),
    /// A fused frame drawn into `n` samples a pixel multisampled, which the tone-map pass's
    /// resolve averages and encodes: with the sRGB curve 8-bit sRGB samples (averaged in
    /// linear), else display values before gamma (RGBA16F).
    Multisamples(u32),
}

impl Holds {
    /// Whether a target holding this, for an image sRGB-encoded or not (`srgb`), is
    /// sRGB-encoded itself.
    pub fn srgb(self, srgb: bool) -> bool {
        srgb && matches!(self, Holds::Image | Holds::Multisamples(_))
    }

    /// The 1/gamma a draw into it encodes with: none into samples (the resolve encodes their
    /// mean).
    pub fn inv_gamma(self, gamma: crate::scene::Gamma) -> f32 {
        match self {
            Holds::Image => inv_gamma(gamma),
            _ => 1.0,
        }
    }
}

impl Target {
    /// Whether it is sRGB-encoded.
    pub fn srgb(&self) -> bool {
        self.srgb
    }

    /// What it holds.
    pub fn holds(&self) -> Holds {
        self.holds
    }

    /// The 1/gamma a draw into it encodes with ([`Holds::inv_gamma`]).
    pub fn inv_gamma(&self, gamma: crate::scene::Gamma) -> f32 {
        self.holds.inv_gamma(gamma)
    }

    /// The fused frame's target: of the G-buffer's size, sharing its depth-stencil so that
    /// per-object draws into it pass the stencil test — 8-bit, or display values before gamma
    /// (RGBA16F) for the resolve; multisampled, with depth and stencil of its own (8-bit
    /// samples with the sRGB curve, [`Holds::Multisamples`]).
    pub(super) fn with_stencil(
        gl: &Gl,
        gbuffer: &GBuffer,
        srgb: bool,
        holds: Holds,
    ) -> Result<Target> {
        let (w, h) = (gbuffer.layer_a.width(), gbuffer.layer_a.height());
        let srgb = holds.srgb(srgb);
        let color = match holds {
            Holds::Image => Self::color(gl, (w, h), srgb)?,
            Holds::Samples(_) => {
                let desc = TextureDesc::target(glow::RGBA16F, glow::RGBA, glow::FLOAT, w, h);
                Texture::new(gl, desc, None)?
            }
            Holds::Multisamples(n) => {
                let format = if srgb {
                    glow::SRGB8_ALPHA8
                } else {
                    glow::RGBA16F
                };
                let m = crate::gl::Multisampled::new(gl, format, n, w, h)?;
                return Ok(Target {
                    color: m.color,
                    framebuffer: m.framebuffer,
                    srgb,
                    holds,
                    _depth_stencil: Some(m.depth_stencil),
                });
            }
        };
        let depth = (&gbuffer.depth_stencil, glow::DEPTH_STENCIL_ATTACHMENT);
        Ok(Target {
            framebuffer: Framebuffer::new(gl, &[&color], Some(depth))?,
            color,
            srgb,
            holds,
            _depth_stencil: None,
        })
    }

    fn color(gl: &Gl, (w, h): (u32, u32), srgb: bool) -> Result<Texture> {
        let format = if srgb {
            glow::SRGB8_ALPHA8
        } else {
            glow::RGBA8
        };
        let mut desc = TextureDesc::target(format, glow::RGBA, glow::UNSIGNED_BYTE, w, h);
        desc.filter = glow::LINEAR;
        Texture::new(gl, desc, None)
    }

    /// The target in `slot`, remade when the size or encoding changed, bound, with the draw
    /// state for full-screen writes.
    pub(super) fn fit<'a>(
        slot: &'a mut Option<Target>,
        gl: &Gl,
        size: (u32, u32),
        srgb: bool,
    ) -> Result<&'a Target> {
        Self::fit_holding(slot, gl, size, srgb, Holds::Image)
    }

    /// [`Target::fit`] for a target that holds `holds`: the 8-bit image, or (any other) one
    /// sample a pixel of display values before the gamma, RGBA32F — a background drawn at a
    /// lower resolution, for the multisampled resolve to read bilinearly.
    pub(super) fn fit_holding<'a>(
        slot: &'a mut Option<Target>,
        gl: &Gl,
        (w, h): (u32, u32),
        srgb: bool,
        holds: Holds,
    ) -> Result<&'a Target> {
        let stale = match slot {
            Some(t) => (t.color.width(), t.color.height(), t.srgb, t.holds) != (w, h, srgb, holds),
            None => true,
        };
        if stale {
            let color = match holds {
                Holds::Image => Self::color(gl, (w, h), srgb)?,
                _ => {
                    let (f, ty) = (glow::RGBA32F, glow::FLOAT);
                    let mut desc = TextureDesc::target(f, glow::RGBA, ty, w, h);
                    desc.filter = glow::LINEAR;
                    Texture::new(gl, desc, None)?
                }
            };
            let framebuffer = Framebuffer::new(gl, &[&color], None)?;
            *slot = Some(Target {
                color,
                framebuffer,
                srgb,
                holds,
                _depth_stencil: None,
            });
        }
        let target = slot.as_ref().expect("made above");
        target.bind_whole(gl);
        Ok(target)
    }

    /// Binds it with the draw state for full-screen writes.
    pub(super) fn bind_whole(&self, gl: &Gl) {
        self.framebuffer.bind();
        DrawState {
            srgb_write: self.srgb,
            ..Default::default()
        }
        .apply(gl);
    }
}

// ---- The parts of the environment's light ----------------------------------------------

/// Which part of the environment's light a draw adds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnvPart {
    /// Its light on the objects, then the background (the frame's).
    Light,
    /// The map itself over the whole target (the `environment` view).
    Map,
    /// The irradiance E(n) / π on the objects (the `irradiance` view).
    Irradiance,
}

/// The `ENVIRONMENT` define of the fused and forward frames' programs (lighting.frag): 0 none,
/// 1 an environment without a sun, 2 with one (environment.glsl's `SUN`).
pub const ENVIRONMENT: super::Define = super::Define {
    name: "ENVIRONMENT",
    values: &[0, 1, 2],
};

/// `env`'s value of [`ENVIRONMENT`] (0 for none).
pub fn environment_define(env: Option<&super::gpu_scene::GpuEnvironment>) -> i32 {
    match env {
        None => 0,
        Some(e) if e.sun.irradiance == glam::Vec3::ZERO => 1,
        Some(_) => 2,
    }
}

/// `env`'s constants by the names `environment.glsl` reads them by.
pub fn environment_values(
    env: &super::gpu_scene::GpuEnvironment,
) -> [(&'static str, crate::gl::Uniform); 9] {
    use crate::gl::Uniform;
    let first_alpha = crate::scene::environment::level_alpha(env.prefiltered.width());
    let (s, c) = (-env.rotation).sin_cos();
    [
        ("u_first_alpha", Uniform::F32(first_alpha as f32)),
        ("u_last_level", Uniform::F32((env.levels() - 1) as f32)),
        ("u_sun_direction", Uniform::Vec3(env.sun.direction)),
        ("u_sun_irradiance", Uniform::Vec3(env.sun.irradiance)),
        ("u_sun_radius", Uniform::F32(env.sun.radius)),
        ("u_intensity", Uniform::F32(env.intensity)),
        ("u_unrotation", Uniform::Vec2(glam::Vec2::new(c, s))),
        (
            "u_specular_occlusion",
            Uniform::Bool(env.specular_occlusion),
        ),
        (
            "u_energy_compensation",
            Uniform::Bool(env.energy_compensation),
        ),
    ]
}

/// Binds `env`'s maps and constants by the names `environment.glsl` reads them by, and the
/// eye, for the programs that include it.
pub fn bind_environment(
    p: &crate::gl::Program,
    env: &super::gpu_scene::GpuEnvironment,
    eye: glam::Vec3,
) {
    p.texture("u_prefiltered", &env.prefiltered);
    p.texture("u_lut", &env.lut);
    p.texture("u_map", &env.map);
    p.texture("u_irradiance", &env.irradiance);
    for (name, value) in environment_values(env) {
        p.set(name, value);
    }
    p.set_vec3("u_camera_position", eye);
}
