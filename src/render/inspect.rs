//! The teaching views: every intermediate buffer of the frame as a picture (`pbr-gl render
//! --view NAME`). Owns its program and an RGBA8 target; `frame.rs` decides what to draw first.

use super::gbuffer::GBuffer;
use super::GpuScene;
use super::Shaders;
use crate::error::{Error, Result};
use crate::gl::{
    DrawState, Framebuffer, FullscreenTriangle, Gl, Program, StencilTest, Texture, TextureDesc,
};
use glam::{Mat4, Vec2};
use glow::HasContext;

/// What to show.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Inspect {
    /// The final image.
    Final,
    /// G-buffer world position, scaled to the scene's bounds (x → red, y → green, z → blue).
    Position,
    /// G-buffer normal (normal map applied), `n · 0.5 + 0.5`.
    Normal,
    /// G-buffer texture coordinates, `fract(uv)` in red and green.
    Uv,
    /// Albedo as the lighting pass samples it.
    Albedo,
    /// Metalness as sampled.
    Metalness,
    /// Roughness as sampled.
    Roughness,
    /// The shadow map of light k (linear depth, near = white).
    Shadow(usize),
    /// The contribution of light k alone, tone-mapped.
    Light(usize),
    /// The luminance buffer in false colour (log scale), with a legend bar.
    Luminance,
}

impl Inspect {
    /// Every view's name, as `--view` takes it.
    pub const NAMES: [&'static str; 10] = [
        "final",
        "position",
        "normal",
        "uv",
        "albedo",
        "metalness",
        "roughness",
        "shadow",
        "light",
        "luminance",
    ];

    /// Every view once, in the order of [`Inspect::NAMES`] and of the viewer's keys 1…9, 0
    /// (light k = 0 for the shadow and single-light views).
    pub const ALL: [Inspect; 10] = [
        Inspect::Final,
        Inspect::Position,
        Inspect::Normal,
        Inspect::Uv,
        Inspect::Albedo,
        Inspect::Metalness,
        Inspect::Roughness,
        Inspect::Shadow(0),
        Inspect::Light(0),
        Inspect::Luminance,
    ];

    /// The view called `name`; `light` is k for `shadow` and `light`.
    pub fn from_name(name: &str, light: usize) -> Option<Self> {
        Some(match name {
            "final" => Inspect::Final,
            "position" => Inspect::Position,
            "normal" => Inspect::Normal,
            "uv" => Inspect::Uv,
            "albedo" => Inspect::Albedo,
            "metalness" => Inspect::Metalness,
            "roughness" => Inspect::Roughness,
            "shadow" => Inspect::Shadow(light),
            "light" => Inspect::Light(light),
            "luminance" => Inspect::Luminance,
            _ => return None,
        })
    }

    /// The view's name.
    pub fn name(&self) -> &'static str {
        match self {
            Inspect::Final => "final",
            Inspect::Position => "position",
            Inspect::Normal => "normal",
            Inspect::Uv => "uv",
            Inspect::Albedo => "albedo",
            Inspect::Metalness => "metalness",
            Inspect::Roughness => "roughness",
            Inspect::Shadow(_) => "shadow",
            Inspect::Light(_) => "light",
            Inspect::Luminance => "luminance",
        }
    }

    fn mode(&self) -> i32 {
        match self {
            Inspect::Position => 1,
            Inspect::Normal => 2,
            Inspect::Uv => 3,
            Inspect::Albedo => 4,
            Inspect::Metalness => 5,
            Inspect::Roughness => 6,
            Inspect::Shadow(_) => 7,
            Inspect::Luminance => 8,
            Inspect::Final | Inspect::Light(_) => 0,
        }
    }
}

/// The inspect pass: its program and its RGBA8 target.
pub struct InspectPass {
    gl: Gl,
    program: Program,
    /// The colour target, its framebuffer, and the generation of the G-buffer whose depth-stencil it shares.
    target: Option<(Texture, Framebuffer, u64)>,
}

/// What the inspect pass reads.
pub struct Inputs<'a> {
    /// The G-buffer of this frame.
    pub gbuffer: &'a GBuffer,
    /// The luminance buffer of this frame.
    pub luminance: &'a Texture,
    /// The shadow map (of the light being shown).
    pub shadow: &'a Texture,
    /// The light's near and far planes, for linearising the shadow map.
    pub shadow_near_far: Vec2,
    /// log10 range of the false-colour view.
    pub range: Vec2,
}

impl InspectPass {
    /// Compiles the program.
    pub fn new(gl: &Gl, shaders: &Shaders) -> Result<Self> {
        Ok(InspectPass {
            gl: gl.clone(),
            program: Self::compile(gl, shaders)?,
            target: None,
        })
    }

    /// Compiles the pass's program.
    pub fn compile(gl: &Gl, shaders: &Shaders) -> Result<Program> {
        let program = shaders.program(gl, "fullscreen.vert", "inspect.frag")?;
        program.bind();
        for (name, unit) in [
            ("u_layer_a", 0),
            ("u_layer_b", 1),
            ("u_albedo", 2),
            ("u_metalness", 3),
            ("u_roughness", 4),
            ("u_depth", 5),
            ("u_luminance", 6),
        ] {
            program.set_i32(name, unit);
        }
        Ok(program)
    }

    /// Replaces the program (shader reloading).
    pub fn set_program(&mut self, program: Program) {
        self.program = program;
    }

    /// The target of the last draw, if any.
    pub fn framebuffer(&self) -> Option<&Framebuffer> {
        self.target.as_ref().map(|(_, fb, _)| fb)
    }

    /// Draws `what` into the pass's target (the size of the G-buffer) and returns it.
    pub fn draw(
        &mut self,
        what: Inspect,
        scene: &GpuScene,
        inputs: &Inputs,
        view_projection: &Mat4,
        quad: &FullscreenTriangle,
    ) -> Result<&Framebuffer> {
        let mode = what.mode();
        if mode == 0 {
            return Err(Error::Invalid {
                what: "view",
                message: format!("{} is not drawn by the inspect pass", what.name()),
            });
        }
        let g = inputs.gbuffer;
        let (w, h) = (g.layer_a.width(), g.layer_a.height());
        if self
            .target
            .as_ref()
            .is_none_or(|(_, _, generation)| *generation != g.generation)
        {
            let color = Texture::new(
                &self.gl,
                TextureDesc::target(glow::RGBA8, glow::RGBA, glow::UNSIGNED_BYTE, w, h),
                None,
            )?;
            let fb = Framebuffer::new(
                &self.gl,
                &[&color],
                Some((&g.depth_stencil, glow::DEPTH_STENCIL_ATTACHMENT)),
            )?;
            self.target = Some((color, fb, g.generation));
        }
        let (_, fb, _) = self.target.as_ref().expect("made above");
        fb.bind();
        crate::gl::prepare_clear(&self.gl);
        // SAFETY: clearing the bound colour attachment.
        unsafe {
            self.gl
                .clear_buffer_f32_slice(glow::COLOR, 0, &[0.0, 0.0, 0.0, 1.0])
        };
        let p = &self.program;
        p.bind();
        p.set_i32("u_mode", mode);
        p.set_vec3(
            "u_bounds_min",
            scene.center - glam::Vec3::splat(scene.radius),
        );
        p.set_vec3("u_bounds_size", glam::Vec3::splat(2.0 * scene.radius));
        p.set_vec2("u_viewport", Vec2::new(w as f32, h as f32));
        p.set_vec2("u_near_far", inputs.shadow_near_far);
        p.set_vec2("u_range", inputs.range);
        g.layer_a.bind(0);
        g.layer_b.bind(1);
        inputs.luminance.bind(6);
        match what {
            Inspect::Shadow(_) | Inspect::Luminance => {
                if let Inspect::Shadow(_) = what {
                    inputs.shadow.set_compare(false);
                    inputs.shadow.bind(5);
                }
                DrawState::default().apply(&self.gl);
                quad.draw();
                inputs.shadow.set_compare(true);
            }
            _ => {
                for (i, object) in scene.objects.iter().enumerate() {
                    DrawState {
                        stencil: StencilTest::Equal(i as u8 + 1),
                        scissor: object.screen_rect(view_projection, w, h),
                        ..Default::default()
                    }
                    .apply(&self.gl);
                    object.albedo.bind(2);
                    object.metalness.bind(3);
                    object.roughness.bind(4);
                    quad.draw();
                }
            }
        }
        crate::gl::check_error(&self.gl, "drawing a teaching view")?;
        Ok(fb)
    }
}
