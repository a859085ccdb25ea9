//! Pass 2: lighting, into the RGBA32F luminance buffer.
//!
//! The buffer is cleared to the ambient colour (the background), then the ambient term
//! `ambient · albedo` is written once per covered pixel, then each light adds its Cook-Torrance
//! contribution with additive blending (ONE, ONE). Both are fullscreen passes drawn once per
//! object with a stencil test against the object's tag from the G-buffer pass: the hardware
//! rejects the other pixels before the fragment shader runs, and each draw binds that object's
//! maps — so several objects, each with its own four maps, share the paper's two-layer G-buffer.

use super::gbuffer::GBuffer;
use super::shadow::ShadowProjection;
use super::Shaders;
use super::{GpuObject, GpuScene};
use crate::error::Result;
use crate::gl::{
    Blend, DrawState, Framebuffer, FullscreenTriangle, Gl, Program, StencilTest, Texture,
    TextureDesc,
};
use crate::scene::{Light, LightKind, ShadowFilter, ShadowSettings};
use glam::{Mat4, Vec2, Vec3};
use glow::HasContext;

/// Texture units, fixed for the whole pass.
mod unit {
    pub const LAYER_A: u32 = 0;
    pub const LAYER_B: u32 = 1;
    pub const ALBEDO: u32 = 2;
    pub const METALNESS: u32 = 3;
    pub const ROUGHNESS: u32 = 4;
    pub const SHADOW: u32 = 5;
    pub const SHADOW_CUBE: u32 = 6;
    pub const SHADOW_ARRAY: u32 = 7;
    pub const LAYER_C: u32 = 8;
}

/// The lighting pass: the ambient and per-light programs and the luminance buffer.
pub struct LightingPass {
    gl: Gl,
    ambient: Program,
    light: Program,
    /// RGBA32F: linear radiance per pixel, the sum of ambient and every light.
    pub luminance: Texture,
    framebuffer: Framebuffer,
    /// Scissor each object's draw to its screen rectangle (on by default; off only to measure).
    pub scissor: bool,
    /// Draw the bench's floor (same reads, no shading math) instead of the lighting.
    pub floor: bool,
    floor_program: Program,
    loop_program: Program,
    /// Read albedo, metalness, roughness from G-buffer layers b and c (set per frame).
    material_layer: bool,
    /// The generation of the G-buffer whose depth-stencil the framebuffer shares.
    generation: u64,
}

/// Lights per pass of the single-pass mode (`MAX_LIGHTS` in lighting_loop.frag).
pub const LOOP_LIGHTS: usize = 16;

impl LightingPass {
    /// Compiles the programs and allocates a luminance buffer the size of `gbuffer`, sharing its
    /// depth-stencil attachment.
    pub fn new(gl: &Gl, shaders: &Shaders, gbuffer: &GBuffer) -> Result<Self> {
        let (ambient, light) = Self::compile(gl, shaders)?;
        let (luminance, framebuffer) = Self::targets(gl, gbuffer)?;
        let floor_program = shaders.program(gl, "fullscreen.vert", "floor.frag")?;
        set_units(&floor_program);
        let loop_program = Self::compile_loop(gl, shaders)?;
        Ok(LightingPass {
            gl: gl.clone(),
            ambient,
            light,
            luminance,
            framebuffer,
            scissor: true,
            floor: false,
            floor_program,
            loop_program,
            material_layer: false,
            generation: gbuffer.generation,
        })
    }

    /// Compiles the single-pass mode's program.
    pub fn compile_loop(gl: &Gl, shaders: &Shaders) -> Result<Program> {
        let p = shaders.program(gl, "fullscreen.vert", "lighting_loop.frag")?;
        set_units(&p);
        Ok(p)
    }

    /// Replaces the single-pass program (shader reloading).
    pub fn set_loop_program(&mut self, p: Program) {
        self.loop_program = p;
    }

    /// Adds up to [`LOOP_LIGHTS`] lights in one pass per object. Each light comes with its
    /// shadow: a layer of `array` seen through its view-projection, or none.
    pub fn draw_lights(
        &self,
        frame: &LightFrame,
        lights: &[(Light, Option<(Mat4, usize)>)],
        array: Option<&Texture>,
        settings: &ShadowSettings,
        size: u32,
    ) {
        assert!(lights.len() <= LOOP_LIGHTS);
        self.framebuffer.bind();
        frame.gbuffer.layer_a.bind(unit::LAYER_A);
        frame.gbuffer.layer_b.bind(unit::LAYER_B);
        if let Some(a) = array {
            a.bind(unit::SHADOW_ARRAY);
        }
        let p = &self.loop_program;
        p.bind();
        self.bind_layout(p, frame.gbuffer);
        p.set_vec3("u_camera_position", frame.camera_position);
        p.set_i32("u_count", lights.len() as i32);
        let mut vp = [Mat4::IDENTITY; LOOP_LIGHTS];
        let mut position_kind = [glam::Vec4::ZERO; LOOP_LIGHTS];
        let mut direction_layer = [glam::Vec4::ZERO; LOOP_LIGHTS];
        let mut color_cos = [glam::Vec4::ZERO; LOOP_LIGHTS];
        let mut cos_inner = [glam::Vec4::ZERO; LOOP_LIGHTS];
        for (i, (light, shadow)) in lights.iter().enumerate() {
            let (kind, direction, cos) = light_params(light);
            position_kind[i] = light.position.extend(kind as f32);
            let layer = shadow.map_or(-1.0, |(_, l)| l as f32);
            direction_layer[i] = direction.extend(layer);
            color_cos[i] = (light.color * light.intensity).extend(cos.x);
            cos_inner[i] = glam::Vec4::new(cos.y, 0.0, 0.0, 0.0);
            if let Some((m, _)) = shadow {
                vp[i] = *m;
            }
        }
        p.set_mat4_array("u_vp", &vp);
        p.set_vec4_array("u_position_kind", &position_kind);
        p.set_vec4_array("u_direction_layer", &direction_layer);
        p.set_vec4_array("u_color_cos", &color_cos);
        p.set_vec4_array("u_cos_inner", &cos_inner);
        let (taps, radius) = filter_params(&settings.filter);
        p.set_i32("u_filter_taps", taps);
        p.set_f32("u_filter_radius", radius);
        p.set_f32("u_shadow_texel", 1.0 / size as f32);
        self.per_object(
            frame.scene,
            &frame.view_projection,
            frame.quad,
            Blend::Additive,
            bind_maps,
        );
    }

    /// Compiles the pass's two programs: (ambient, per light).
    pub fn compile(gl: &Gl, shaders: &Shaders) -> Result<(Program, Program)> {
        let ambient = shaders.program(gl, "fullscreen.vert", "ambient.frag")?;
        set_units(&ambient);
        let light = shaders.program(gl, "fullscreen.vert", "lighting.frag")?;
        set_units(&light);
        Ok((ambient, light))
    }

    /// Replaces the programs (shader reloading).
    pub fn set_programs(&mut self, (ambient, light): (Program, Program)) {
        self.ambient = ambient;
        self.light = light;
    }

    fn targets(gl: &Gl, gbuffer: &GBuffer) -> Result<(Texture, Framebuffer)> {
        let (w, h) = (gbuffer.layer_a.width(), gbuffer.layer_a.height());
        let luminance = Texture::new(
            gl,
            TextureDesc::target(glow::RGBA32F, glow::RGBA, glow::FLOAT, w, h),
            None,
        )?;
        let framebuffer = Framebuffer::new(
            gl,
            &[&luminance],
            Some((&gbuffer.depth_stencil, glow::DEPTH_STENCIL_ATTACHMENT)),
        )?;
        Ok((luminance, framebuffer))
    }

    /// Follows a resized G-buffer (and its layout: two layers, or with the material layer).
    pub fn resize(&mut self, gbuffer: &GBuffer) -> Result<()> {
        self.material_layer = gbuffer.layer_c.is_some();
        // A new G-buffer has a new depth-stencil texture: the luminance framebuffer shares it.
        if self.generation != gbuffer.generation {
            (self.luminance, self.framebuffer) = Self::targets(&self.gl, gbuffer)?;
            self.generation = gbuffer.generation;
        }
        Ok(())
    }

    /// Binds G-buffer layer c (if any) and tells `program` which layout the G-buffer has.
    fn bind_layout(&self, program: &Program, gbuffer: &GBuffer) {
        program.set_i32("u_material_layer", self.material_layer as i32);
        if let Some(c) = &gbuffer.layer_c {
            c.bind(unit::LAYER_C);
        }
    }

    /// The luminance framebuffer, for reading back.
    pub fn framebuffer(&self) -> &Framebuffer {
        &self.framebuffer
    }

    /// Clears the buffer to `ambient` and writes `ambient · albedo` on every object's pixels.
    pub fn draw_ambient(
        &self,
        scene: &GpuScene,
        gbuffer: &GBuffer,
        ambient: Vec3,
        view_projection: &Mat4,
        quad: &FullscreenTriangle,
    ) {
        self.framebuffer.bind();
        crate::gl::prepare_clear(&self.gl);
        // SAFETY: clearing the bound colour attachment.
        unsafe {
            self.gl
                .clear_buffer_f32_slice(glow::COLOR, 0, &[ambient.x, ambient.y, ambient.z, 1.0]);
        }
        gbuffer.layer_b.bind(unit::LAYER_B);
        self.ambient.bind();
        self.ambient.set_vec3("u_ambient", ambient);
        self.bind_layout(&self.ambient, gbuffer);
        self.per_object(scene, view_projection, quad, Blend::Replace, |o| {
            o.albedo.bind(unit::ALBEDO)
        });
    }

    /// Adds one light's contribution on every object's pixels, shadowed by `shadow`.
    pub fn draw_light(&self, frame: &LightFrame, light: &Light, shadow: &LightShadow) {
        self.framebuffer.bind();
        frame.gbuffer.layer_a.bind(unit::LAYER_A);
        frame.gbuffer.layer_b.bind(unit::LAYER_B);
        let p = &self.light;
        p.bind();
        self.bind_layout(p, frame.gbuffer);
        p.set_vec3("u_camera_position", frame.camera_position);
        p.set_vec3("u_light_position", light.position);
        p.set_vec3("u_light_color", light.color * light.intensity);
        let (kind, direction, cos) = light_params(light);
        p.set_i32("u_light_kind", kind);
        p.set_vec3("u_light_direction", direction);
        p.set_vec2("u_spot_cos", cos);
        let (taps, radius) = filter_params(&shadow.settings.filter);
        p.set_i32("u_filter_taps", taps);
        p.set_f32("u_filter_radius", radius);
        p.set_f32("u_shadow_texel", 1.0 / shadow.size as f32);
        match shadow.projection {
            ShadowProjection::None => p.set_i32("u_shadow_mode", 0),
            ShadowProjection::Map {
                view_projection, ..
            } => {
                p.set_i32("u_shadow_mode", 1);
                p.set_mat4("u_light_view_projection", &view_projection);
                if let Some(m) = shadow.map {
                    m.bind(unit::SHADOW);
                }
            }
            ShadowProjection::Cube { far, .. } => {
                p.set_i32("u_shadow_mode", 2);
                p.set_f32("u_shadow_far", far);
                // A constant bias of `bias_constant` depth steps of a 24-bit buffer, plus the
                // slope factor applied to one texel's worth of depth (cube faces are 90°).
                let s = shadow.settings;
                let texel = 2.0 / shadow.size as f32;
                p.set_f32(
                    "u_cube_bias",
                    s.bias_constant * 6e-8 + s.bias_slope * texel * 0.01,
                );
                if let Some(c) = shadow.cube {
                    c.bind(unit::SHADOW_CUBE);
                }
            }
        }
        if self.floor {
            self.floor_program.bind();
            if let Some(m) = shadow.map {
                m.bind(unit::SHADOW);
            }
        }
        self.per_object(
            frame.scene,
            &frame.view_projection,
            frame.quad,
            Blend::Additive,
            bind_maps,
        );
    }
}

/// What every light's lighting pass of a frame shares.
pub struct LightFrame<'a> {
    /// The scene.
    pub scene: &'a GpuScene,
    /// Its G-buffer.
    pub gbuffer: &'a GBuffer,
    /// The eye.
    pub camera_position: Vec3,
    /// The camera's view-projection (for per-object scissor rectangles).
    pub view_projection: Mat4,
    /// The fullscreen triangle.
    pub quad: &'a FullscreenTriangle,
}

/// One light's shadow: how it was made and the map it is in.
pub struct LightShadow<'a> {
    /// The projection of [`crate::render::shadow::plan`].
    pub projection: ShadowProjection,
    /// The 2D map, for `ShadowProjection::Map`.
    pub map: Option<&'a Texture>,
    /// The cube map, for `ShadowProjection::Cube`.
    pub cube: Option<&'a Texture>,
    /// The map's side in texels.
    pub size: u32,
    /// Filter and bias.
    pub settings: ShadowSettings,
}

impl LightingPass {
    /// Draws the bound program once per object, on that object's pixels only (stencil equal to
    /// its tag, scissored to its screen rectangle), after `bind` binds its maps.
    fn per_object(
        &self,
        scene: &GpuScene,
        view_projection: &Mat4,
        quad: &FullscreenTriangle,
        blend: Blend,
        bind: impl Fn(&GpuObject),
    ) {
        if self.material_layer {
            // The maps are in the G-buffer already: one draw covers every object.
            DrawState {
                blend,
                stencil: StencilTest::Covered,
                ..Default::default()
            }
            .apply(&self.gl);
            quad.draw();
            return;
        }
        for (i, object) in scene.objects.iter().enumerate() {
            DrawState {
                blend,
                stencil: StencilTest::Equal(i as u8 + 1),
                scissor: self.scissor_rect(object, view_projection),
                ..Default::default()
            }
            .apply(&self.gl);
            bind(object);
            quad.draw();
        }
    }

    /// Limits an object's fullscreen draw to the screen rectangle of its bounds: the stencil
    /// test alone still makes the rasterizer visit every pixel of the view for every object
    /// (measured: ~0.25 ms per draw at 512² on llvmpipe, see docs/frame.md).
    fn scissor_rect(&self, object: &GpuObject, view_projection: &Mat4) -> Option<[i32; 4]> {
        if !self.scissor {
            return None;
        }
        object.screen_rect(
            view_projection,
            self.luminance.width(),
            self.luminance.height(),
        )
    }
}

/// Points every sampler the lighting shaders declare at its fixed texture unit. Samplers a
/// program does not declare are skipped (GL ignores absent uniforms).
fn set_units(program: &Program) {
    program.bind();
    for (name, u) in [
        ("u_layer_a", unit::LAYER_A),
        ("u_layer_b", unit::LAYER_B),
        ("u_layer_c", unit::LAYER_C),
        ("u_albedo", unit::ALBEDO),
        ("u_metalness", unit::METALNESS),
        ("u_roughness", unit::ROUGHNESS),
        ("u_shadow_map", unit::SHADOW),
        ("u_shadow_cube", unit::SHADOW_CUBE),
        ("u_shadow_maps", unit::SHADOW_ARRAY),
    ] {
        program.set_i32(name, u as i32);
    }
}

/// (taps, radius in texels) of the shadow filter as the shaders take them; 1 tap is one
/// hardware comparison.
fn filter_params(filter: &ShadowFilter) -> (i32, f32) {
    match *filter {
        ShadowFilter::Hardware => (1, 0.0),
        ShadowFilter::Poisson { taps, radius } => (taps as i32, radius),
    }
}

/// (kind code, direction, (cos outer, cos inner)) as the shaders take them.
fn light_params(light: &Light) -> (i32, Vec3, Vec2) {
    match light.kind {
        LightKind::Point => (0, Vec3::ZERO, Vec2::ZERO),
        LightKind::Spot {
            direction,
            inner_deg,
            outer_deg,
        } => (
            1,
            direction,
            Vec2::new(outer_deg.to_radians().cos(), inner_deg.to_radians().cos()),
        ),
        LightKind::Directional { direction } => (2, direction, Vec2::ZERO),
    }
}

fn bind_maps(object: &GpuObject) {
    object.albedo.bind(unit::ALBEDO);
    object.metalness.bind(unit::METALNESS);
    object.roughness.bind(unit::ROUGHNESS);
}
