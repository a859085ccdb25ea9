//! The lights' pass, into the RGBA32F luminance buffer: each light adds its Cook-Torrance
//! contribution with additive blending (ONE, ONE), a fullscreen draw per object
//! ([`ObjectDraws`]). The paper's frame draws one light per pass, right after its shadow pass;
//! the single-pass mode loops over up to [`LOOP_LIGHTS`] lights in one pass. Both read the
//! lights from one uniform block that [`pack_light`] fills.

use super::gpu_scene::GpuEnvironment;
use super::shared::{
    bind_environment, environment_define, gamma_power, operator, GBuffer, Holds, ObjectDraws,
    Target,
};
use super::{Pass, PassInfo, ProgramKey, Programs, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{Blend, Framebuffer, Gl, Texture, TextureDesc, UniformBuffer};
use crate::scene::{Light, LightKind, ShadowFilter, ShadowSettings};
use glam::{Mat4, Vec3};

pub(crate) mod compiled_in;
mod shaders;
use shaders::{max_lights, FLOOR, FORWARD, FUSED, LIGHTING, TERMS};

/// Lights a loop pass takes, at most and at each map size: a setting's rule (the shadow maps'
/// memory), kept with the shadow settings so that the scene's budget counts it too.
pub use crate::scene::{loop_batch, LOOP_LIGHTS};

/// One light as lights.glsl's `struct Light` holds it (std140: five vec4 and a mat4).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuLight {
    /// xyz position; w kind (0 point, 1 spot, 2 directional).
    pub position_kind: [f32; 4],
    /// xyz unit direction; w cos(outer).
    pub direction_cos: [f32; 4],
    /// xyz colour × intensity; w cos(inner).
    pub color_cos: [f32; 4],
    /// x mode (0 none, 1 array layer, 2 cube); y layer; z filter radius in texture units.
    pub shadow: [f32; 4],
    /// x far (cube maps store distance / far); y bias in stored units; z 1 for glTF's spot
    /// ramp; w the normal offset in map units (texels × 2 / size: the shader scales it to
    /// world units where the point is).
    pub cube: [f32; 4],
    /// World → the light's shadow clip space (mode 1).
    pub shadow_vp: [f32; 16],
}

/// shadows.glsl's `SHADOW_LOOKUP` for a pass of `lights` filtered by `filter`: the cube map
/// (2, 3) when one of them — the one light of a per-light pass — has it, else 2D maps (0, 1);
/// one comparison (0, 2) or the Poisson disk (1, 3). Each program looks up one kind of map,
/// one way.
fn shadow_lookup(lights: &[GpuLight], filter: ShadowFilter) -> i32 {
    let cube = lights.iter().any(|l| l.shadow[0] == 2.0);
    debug_assert!(
        !cube || lights.len() == 1,
        "a cube map is a pass's one light"
    );
    2 * i32::from(cube) + i32::from(matches!(filter, ShadowFilter::Poisson { .. }))
}

/// Where a light's shadow is, as the lighting pass reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightShadow {
    /// No shadow.
    None,
    /// A layer of the bound depth array, made through `view_projection`.
    Layer {
        /// The layer.
        layer: u32,
        /// World → the light's clip space.
        view_projection: Mat4,
    },
    /// The bound cube map, holding distance / `far`.
    Cube {
        /// Far plane.
        far: f32,
    },
}

/// Packs `light` and its shadow (a map of `size` texels, filtered and biased by `settings`)
/// into the one encoding every lighting program reads.
pub fn pack_light(
    light: &Light,
    shadow: LightShadow,
    size: u32,
    settings: &ShadowSettings,
) -> GpuLight {
    let (kind, direction, cos_outer, cos_inner) = match light.kind {
        LightKind::Point => (0.0, Vec3::ZERO, 0.0, 0.0),
        LightKind::Spot {
            direction,
            inner_deg,
            outer_deg,
        } => (
            1.0,
            direction,
            outer_deg.to_radians().cos(),
            inner_deg.to_radians().cos(),
        ),
        LightKind::Directional { direction } => (2.0, direction, 0.0, 0.0),
    };
    let texel = 1.0 / size.max(1) as f32;
    let radius = match settings.filter {
        ShadowFilter::Hardware => 0.0,
        ShadowFilter::Poisson { radius, .. } => radius * texel,
    };
    let (mode, layer, vp, far, bias) = match shadow {
        LightShadow::None => (0.0, 0.0, Mat4::IDENTITY, 0.0, 0.0),
        LightShadow::Layer {
            layer,
            view_projection,
        } => (1.0, layer as f32, view_projection, 0.0, 0.0),
        // A constant bias of `bias_constant` depth steps of a 24-bit buffer, plus the slope
        // factor applied to one texel's worth of depth (cube faces are 90°, 2 units wide).
        LightShadow::Cube { far } => (
            2.0,
            0.0,
            Mat4::IDENTITY,
            far,
            settings.bias_constant * 6e-8 + settings.bias_slope * 2.0 * texel * 0.01,
        ),
    };
    let radius = if mode == 2.0 { radius * 2.0 } else { radius };
    GpuLight {
        position_kind: light.position.extend(kind).to_array(),
        direction_cos: direction.extend(cos_outer).to_array(),
        color_cos: (light.color * light.intensity).extend(cos_inner).to_array(),
        shadow: [mode, layer, radius, light.range.unwrap_or(0.0)],
        cube: [
            far,
            bias,
            (light.spot_ramp == crate::scene::SpotRamp::Squared) as u32 as f32,
            settings.bias_normal * 2.0 * texel,
        ],
        shadow_vp: vp.to_cols_array(),
    }
}

/// The maps a lighting draw binds.
#[derive(Clone, Copy, Default)]
pub struct ShadowMaps<'a> {
    /// The depth array whose layers the lights' `LightShadow::Layer` name.
    pub array: Option<&'a Texture>,
    /// The cube map of a `LightShadow::Cube` light.
    pub cube: Option<&'a Texture>,
}

/// What a fused frame's one draw adds to its lights: the flat ambient term (zero where the
/// environment's light replaces it), the environment's light, and over the G-buffer the SSAO
/// result (its texture and radius) that darkens both.
#[derive(Clone, Copy, Default)]
pub struct Ambient<'a> {
    /// The ambient colour.
    pub flat: Vec3,
    /// The environment, when the scene has one.
    pub environment: Option<&'a GpuEnvironment>,
    /// The SSAO pass's result, when it ran (never in a forward frame).
    pub ssao: Option<(&'a Texture, f32)>,
}

/// The lighting pass: the luminance buffer and the lights' uniform block.
pub struct LightingPass {
    gl: Gl,
    /// RGBA32F: linear radiance per pixel, the sum of ambient and every light.
    pub luminance: Texture,
    framebuffer: Framebuffer,
    lights: UniformBuffer,
    /// Draw the bench's floor (same reads, no shading math) instead of the per-light lighting.
    pub floor: bool,
    /// A fused or forward draw's frame compiled into its program once it repeats.
    pub(crate) compiled_in: compiled_in::CompiledIn,
    /// The generation of the G-buffer whose depth-stencil the framebuffer shares.
    generation: u64,
    /// The fused frame's 8-bit target (sharing the G-buffer's depth-stencil), and the
    /// G-buffer generation it was made for.
    fused: Option<(Target, u64)>,
    /// The device is llvmpipe: a multisampled forward draw tests depth after its shader
    /// (`MULTISAMPLED 1`, lighting.frag), which pays there and would cost a GPU its early test.
    llvmpipe: bool,
}

impl Pass for LightingPass {
    const INFO: PassInfo = PassInfo {
        name: "lighting",
        about: "per light, Cook-Torrance shading added ONE/ONE into the luminance buffer",
        timed: true,
        // The shading model and (for the loop, whose lights never have cube maps) the cube
        // shadow lookup are compiled in, not chosen by uniforms: llvmpipe runs both sides of a
        // uniform branch, which cost the PBR frame the Blinn-Phong and cube code at every
        // pixel (docs/performance.md). A frame compiles only the programs it uses.
        programs: &[&LIGHTING, &TERMS, &FLOOR, &FUSED, &FORWARD],
        views: &[
            ViewDesc {
                name: "light",
                about: "light K alone, no ambient, no environment, tone-mapped",
                show: Show::LightAlone,
            },
            ViewDesc {
                name: "luminance",
                about: "the luminance buffer in false colour, log scale, with a legend",
                show: Show::Luminance,
            },
            ViewDesc {
                name: "brdf-d",
                about: "light K's distribution term D (GGX), false colour, log scale",
                show: Show::Term(1),
            },
            ViewDesc {
                name: "brdf-g",
                about: "light K's geometry term G (Smith-Schlick), 0 black … 1 white",
                show: Show::Term(2),
            },
            ViewDesc {
                name: "brdf-f",
                about: "light K's Fresnel term F (Schlick), as colour, 0 … 1",
                show: Show::Term(3),
            },
            ViewDesc {
                name: "brdf-kd",
                about: "light K's diffuse weight kD = (1 − F)(1 − metalness), as colour, 0 … 1",
                show: Show::Term(4),
            },
            ViewDesc {
                name: "brdf-diffuse",
                about: "light K's diffuse lobe kD · albedo / π, false colour, log scale",
                show: Show::Term(5),
            },
            ViewDesc {
                name: "brdf-specular",
                about: "light K's specular lobe D G F / (4 n·v n·l), false colour, log scale",
                show: Show::Term(6),
            },
            ViewDesc {
                name: "ndotl",
                about: "light K's incidence cosine n·l, 0 black … 1 white",
                show: Show::Term(7),
            },
        ],
    };

    fn new(gl: &Gl) -> Result<Self> {
        let (luminance, framebuffer) = Self::targets(gl, None, 1, 1)?;
        Ok(LightingPass {
            gl: gl.clone(),
            luminance,
            framebuffer,
            lights: UniformBuffer::new(gl, LOOP_LIGHTS * std::mem::size_of::<GpuLight>())?,
            floor: false,
            compiled_in: compiled_in::CompiledIn::new(),
            generation: 0,
            fused: None,
            llvmpipe: crate::gl::describe(gl).1.contains("llvmpipe"),
        })
    }

    fn output(&self, name: &str) -> Option<&Texture> {
        (name == "luminance").then_some(&self.luminance)
    }
}

impl LightingPass {
    fn targets(
        gl: &Gl,
        gbuffer: Option<&GBuffer>,
        w: u32,
        h: u32,
    ) -> Result<(Texture, Framebuffer)> {
        let luminance = Texture::new(
            gl,
            TextureDesc::target(glow::RGBA32F, glow::RGBA, glow::FLOAT, w, h),
            None,
        )?;
        let depth = gbuffer.map(|g| (&g.depth_stencil, glow::DEPTH_STENCIL_ATTACHMENT));
        let framebuffer = Framebuffer::new(gl, &[&luminance], depth)?;
        Ok((luminance, framebuffer))
    }

    /// Follows a resized G-buffer: a new G-buffer has a new depth-stencil texture, which the
    /// luminance framebuffer shares.
    pub fn resize(&mut self, gbuffer: &GBuffer) -> Result<()> {
        if self.generation != gbuffer.generation {
            let (w, h) = (gbuffer.layer_a.width(), gbuffer.layer_a.height());
            (self.luminance, self.framebuffer) = Self::targets(&self.gl, Some(gbuffer), w, h)?;
            self.generation = gbuffer.generation;
        }
        Ok(())
    }

    /// The luminance framebuffer (the ambient pass clears it; read back for `--hdr`).
    pub fn framebuffer(&self) -> &Framebuffer {
        &self.framebuffer
    }

    /// Binds `p` over the luminance buffer with the G-buffer, `lights` in the uniform block and
    /// the eye: what every lighting program reads.
    fn bind<'p>(
        &self,
        p: &'p crate::gl::Program,
        objects: &ObjectDraws,
        eye: Vec3,
        lights: &[GpuLight],
    ) -> &'p crate::gl::Program {
        self.bind_into(&self.framebuffer, p, objects, eye, lights)
    }

    /// [`LightingPass::bind`] over `target`.
    fn bind_into<'p>(
        &self,
        target: &Framebuffer,
        p: &'p crate::gl::Program,
        objects: &ObjectDraws,
        eye: Vec3,
        lights: &[GpuLight],
    ) -> &'p crate::gl::Program {
        self.lights.write(bytemuck::cast_slice(lights));
        target.bind();
        p.bind();
        objects.gbuffer.bind(p);
        p.block("Lights", &self.lights);
        p.set_i32("u_light_count", lights.len() as i32);
        p.set_vec3("u_camera_position", eye);
        p
    }

    /// Writes one factor of the BRDF for `light` (`term`, as `lighting.frag`'s TERM_VIEW
    /// numbers it) on every object's pixels, replacing the luminance buffer's contents there.
    pub fn draw_term(
        &self,
        programs: &Programs,
        objects: &ObjectDraws,
        eye: Vec3,
        light: &GpuLight,
        term: i32,
    ) -> Result<()> {
        let program = programs.get(TERMS.plain())?;
        let p = self.bind(&program, objects, eye, std::slice::from_ref(light));
        p.set_i32("u_term", term);
        objects.draw(&self.gl, p, Blend::Replace);
        Ok(())
    }

    /// The fused frame's target for `gbuffer`, made (or remade, for a new G-buffer or
    /// encoding): 8-bit, or display values before gamma for the resolve (`holds`); the draws
    /// into it bind it.
    pub fn fused_target(&mut self, gbuffer: &GBuffer, srgb: bool, holds: Holds) -> Result<&Target> {
        let fits = self.fused.as_ref().is_some_and(|(t, g)| {
            *g == gbuffer.generation && t.srgb() == holds.srgb(srgb) && t.holds() == holds
        });
        if !fits {
            let target = Target::with_stencil(&self.gl, gbuffer, srgb, holds)?;
            self.fused = Some((target, gbuffer.generation));
        }
        Ok(&self.fused.as_ref().expect("made above").0)
    }

    /// The fused frame's target as the last fused frame left it.
    pub fn fused(&self) -> Option<&Target> {
        self.fused.as_ref().map(|(t, _)| t)
    }

    /// The fused frame's one lighting draw (`FUSED 1`): the ambient term and the
    /// environment's light (`ambient`), `lights` — one in the paper's per-light pass (with
    /// its cube map where it has one), else up to [`LOOP_LIGHTS`] — then tone map and gamma, on
    /// every object's pixels, written into the fused target (bound by
    /// [`LightingPass::fused_target`], its background drawn before).
    #[allow(clippy::too_many_arguments)]
    pub fn draw_fused(
        &self,
        programs: &Programs,
        objects: &ObjectDraws,
        eye: Vec3,
        lights: &[GpuLight],
        maps: ShadowMaps,
        render: &crate::scene::RenderSettings,
        ambient: &Ambient,
    ) -> Result<()> {
        let Some((target, _)) = self.fused.as_ref() else {
            return Ok(());
        };
        let max = max_lights(lights);
        let ssao = ambient.ssao;
        let env = environment_define(ambient.environment);
        let op = operator(render.tonemap);
        let inv_gamma = target.inv_gamma(render.gamma);
        let power = gamma_power(inv_gamma);
        let compiled = self.compiled_in.check(lights, render, inv_gamma, ambient);
        objects.by_material(|material, keep| {
            let ao = i32::from(ssao.is_some());
            let shadows = shadow_lookup(lights, render.shadow.filter);
            let key = FUSED.variant(&[max, op, ao, env, material, shadows, power]);
            let program = self.compiled_in.program(programs, key, &compiled)?;
            let p =
                self.bind_tone_mapped(target, &program, objects, eye, (lights, render, ambient));
            self.bind_shadows(p, &maps, &render.shadow);
            super::shared::bind_ao(p, ssao, &objects.view);
            objects.draw_srgb_where(&self.gl, p, Blend::Replace, target.srgb(), keep);
            Ok(())
        })
    }

    /// The forward frame's one lighting draw (`FORWARD 1`): what [`LightingPass::draw_fused`]
    /// draws, from each object's own triangles, depth-tested, into the fused target (cleared
    /// to the background before); the G-buffer is not read.
    #[allow(clippy::too_many_arguments)]
    pub fn draw_forward(
        &self,
        programs: &Programs,
        objects: &ObjectDraws,
        eye: Vec3,
        lights: &[GpuLight],
        maps: ShadowMaps,
        render: &crate::scene::RenderSettings,
        ambient: &Ambient,
    ) -> Result<()> {
        let Some((target, _)) = self.fused.as_ref() else {
            return Ok(());
        };
        let max = max_lights(lights);
        let env = environment_define(ambient.environment);
        let op = operator(render.tonemap);
        let shadows = shadow_lookup(lights, render.shadow.filter);
        let inv_gamma = target.inv_gamma(render.gamma);
        let power = gamma_power(inv_gamma);
        let compiled = self.compiled_in.check(lights, render, inv_gamma, ambient);
        let multisampled = matches!(target.holds(), Holds::Multisamples(_)) && self.llvmpipe;
        let multisampled = i32::from(multisampled);
        super::shared::by_mesh_group(objects.scene, true, |g, in_group| {
            let (cut, material) = (i32::from(g.cut), i32::from(g.sampled));
            let scalar = i32::from(g.scalar_maps);
            let values = [
                max,
                op,
                cut,
                env,
                material,
                shadows,
                power,
                multisampled,
                scalar,
            ];
            let key = FORWARD.variant(&values);
            let program = self.compiled_in.program(programs, key, &compiled)?;
            let p =
                self.bind_tone_mapped(target, &program, objects, eye, (lights, render, ambient));
            self.bind_shadows(p, &maps, &render.shadow);
            p.set_mat4("u_view_projection", &objects.view_projection);
            // Each covered pixel's stencil 1, so that the background is drawn after them
            // where it is 0 (the G-buffer's stencil, which is not drawn).
            let base = crate::gl::DrawState {
                srgb_write: target.srgb(),
                stencil: crate::gl::StencilTest::Write(1),
                ..Default::default()
            };
            let keep = |i, _: &mut _| in_group(i);
            super::shared::draw_meshes(&self.gl, objects.scene, eye, p, base, keep);
            Ok(())
        })
    }

    /// [`LightingPass::bind_into`] for a draw that tone-maps (`FUSED 1`): the ambient term
    /// and the environment, the exposure, the white point and the gamma too.
    fn bind_tone_mapped<'p>(
        &self,
        target: &Target,
        p: &'p crate::gl::Program,
        objects: &ObjectDraws,
        eye: Vec3,
        (lights, render, ambient): (&[GpuLight], &crate::scene::RenderSettings, &Ambient),
    ) -> &'p crate::gl::Program {
        let p = self.bind_into(&target.framebuffer, p, objects, eye, lights);
        p.set_vec3("u_ambient", ambient.flat);
        if let Some(env) = ambient.environment {
            bind_environment(p, env, eye);
        }
        p.set_f32("u_exposure", render.exposure);
        p.set_f32("u_white", render.white_point);
        p.set_f32("u_inv_gamma", target.inv_gamma(render.gamma));
        p
    }

    fn bind_shadows(&self, p: &crate::gl::Program, maps: &ShadowMaps, settings: &ShadowSettings) {
        p.set_i32(
            "u_filter_taps",
            match settings.filter {
                ShadowFilter::Hardware => 1,
                ShadowFilter::Poisson { taps, .. } => taps as i32,
            },
        );
        if let Some(a) = maps.array {
            p.texture("u_shadow_maps", a);
        }
        if let Some(c) = maps.cube {
            p.texture("u_shadow_cube", c);
        }
    }

    /// The program a pass of `lights` lights draws with: the paper's per-light program for one,
    /// the loop for more, in the `shading` model, its material from where `material` says
    /// ([`super::shared::MATERIAL`]; the bench's floor instead, for one light).
    fn program(
        lights: &[GpuLight],
        floor: bool,
        render: &crate::scene::RenderSettings,
        material: i32,
    ) -> ProgramKey {
        let phong = i32::from(render.shading == crate::scene::Shading::Phong);
        let shadows = shadow_lookup(lights, render.shadow.filter);
        match (lights.len(), floor) {
            (1, true) => FLOOR.plain(),
            _ => LIGHTING.variant(&[max_lights(lights), phong, material, shadows]),
        }
    }

    /// Adds `lights` (at most [`LOOP_LIGHTS`]; one in the paper's frame) on every object's
    /// pixels, each shadowed as its `LightShadow` says, through `maps`.
    pub fn draw(
        &self,
        programs: &Programs,
        objects: &ObjectDraws,
        eye: Vec3,
        lights: &[GpuLight],
        maps: ShadowMaps,
        render: &crate::scene::RenderSettings,
    ) -> Result<()> {
        let settings = &render.shadow;
        assert!(
            lights.len() <= LOOP_LIGHTS,
            "at most {LOOP_LIGHTS} lights a pass"
        );
        objects.by_material(|material, keep| {
            let key = Self::program(lights, self.floor, render, material);
            let program = programs.get(key)?;
            let p = self.bind(&program, objects, eye, lights);
            self.bind_shadows(p, &maps, settings);
            objects.draw_srgb_where(&self.gl, p, Blend::Additive, false, keep);
            Ok(())
        })
    }
}
