//! The teaching views' pass: draws one intermediate buffer of the frame as a picture into an
//! RGBA8 target, in the mode its [`super::ViewDesc`] names (`inspect.frag`); `frame/`
//! decides what to draw first.

use super::shared::GBuffer;
use super::shared::ObjectDraws;
use super::{Pass, PassInfo, Programs, Shader, Show};
use crate::error::{Error, Result};
use crate::gl::{Blend, Clear, DrawState, Framebuffer, Gl, Sampler, Texture, TextureDesc};
use glam::Vec2;

/// Every view inspect.frag draws, by `u_mode`.
static INSPECT: Shader = Shader::fullscreen("inspect", "inspect.frag");

/// The inspect pass: its RGBA8 target and the sampler that reads raw shadow depth.
pub struct InspectPass {
    gl: Gl,
    /// The colour target, its framebuffer, and the generation of the G-buffer whose depth-stencil it shares.
    target: Option<(Texture, Framebuffer, u64)>,
    raw_depth: Sampler,
}

impl Pass for InspectPass {
    const INFO: PassInfo = PassInfo {
        name: "inspect",
        about: "the teaching views: an intermediate buffer as a picture",
        timed: false,
        programs: &[&INSPECT],
        views: &[],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(InspectPass {
            gl: gl.clone(),
            target: None,
            raw_depth: Sampler::raw_depth(gl)?,
        })
    }
}

/// What a view reads besides the G-buffer.
#[derive(Clone, Copy)]
pub enum Source<'a> {
    /// The G-buffer and the objects' maps.
    Surface,
    /// The luminance buffer, over this log10 range.
    Luminance(&'a Texture, Vec2),
    /// Layer 0 of a shadow map array, linearised with these near and far planes.
    Shadow(&'a Texture, Vec2),
    /// A one-channel texture.
    Grey(&'a Texture),
    /// A colour texture of radiance, and the exposure it is shown at.
    Color(&'a Texture, f32),
}

impl InspectPass {
    /// The target of the last draw, if any.
    pub fn framebuffer(&self) -> Option<&Framebuffer> {
        self.target.as_ref().map(|(_, fb, _)| fb)
    }

    fn target(&mut self, g: &GBuffer) -> Result<()> {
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
        Ok(())
    }

    /// Draws `show` (a mode of inspect.frag) from `source` into the pass's target (the size of
    /// the G-buffer) and returns it.
    pub fn draw(
        &mut self,
        programs: &Programs,
        show: Show,
        objects: &ObjectDraws,
        source: Source,
    ) -> Result<&Framebuffer> {
        let mode = match show {
            Show::Surface(m) => m,
            Show::ShadowMap => 8,
            Show::Luminance => 9,
            Show::Grey(_) => 10,
            Show::Color(_) => 11,
            Show::Final
            | Show::LightAlone
            | Show::AmbientAlone
            | Show::Term(_)
            | Show::Environment(_) => {
                return Err(Error::Invalid {
                    what: "view",
                    message: format!("{show:?} is not drawn by the inspect pass"),
                })
            }
        };
        let gl = self.gl.clone();
        let g = objects.gbuffer;
        self.target(g)?;
        let fb = &self.target.as_ref().expect("made above").1;
        let raw_depth = &self.raw_depth;
        fb.clear(&[Clear::Color(0, [0.0, 0.0, 0.0, 1.0])]);
        let program = programs.get(INSPECT.plain())?;
        let p = &*program;
        p.bind();
        g.bind(p);
        let scene = objects.scene;
        p.set_i32("u_mode", mode);
        p.set_vec3(
            "u_bounds_min",
            scene.center - glam::Vec3::splat(scene.radius),
        );
        p.set_vec3("u_bounds_size", glam::Vec3::splat(2.0 * scene.radius));
        p.set_vec2(
            "u_viewport",
            Vec2::new(fb.width() as f32, fb.height() as f32),
        );
        match source {
            Source::Surface => objects.draw(&gl, p, Blend::Replace),
            Source::Luminance(t, range) => {
                p.texture("u_luminance", t);
                p.set_vec2("u_range", range);
            }
            Source::Shadow(t, near_far) => {
                p.texture_with("u_depth", t, Some(raw_depth));
                p.set_vec2("u_near_far", near_far);
            }
            Source::Grey(t) => p.texture("u_show", t),
            Source::Color(t, exposure) => {
                p.texture("u_show", t);
                p.set_f32("u_exposure", exposure);
            }
        }
        if !matches!(source, Source::Surface) {
            DrawState::default().apply(&gl);
            objects.quad.draw();
        }
        crate::gl::check_error(&gl, "drawing a teaching view")?;
        Ok(fb)
    }
}
