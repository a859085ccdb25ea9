//! The ambient term: the luminance buffer cleared to the ambient colour (the background), then
//! `ambient · albedo · occlusion · ssao` written once on every object's pixels, unshadowed —
//! the paper's flat ambient, darkened by each object's AO map and, when it is on, by the SSAO
//! pass. Drawn once per object with a stencil test, so that object's maps are the ones bound.

use super::shared::{ObjectDraws, MATERIAL};
use super::{Define, Pass, PassInfo, Programs, Shader, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{Blend, Clear, DrawState, Framebuffer, Gl, StencilTest, Texture};
use glam::Vec3;

/// The ambient pass (it draws into the lighting pass's luminance buffer).
pub struct AmbientPass {
    gl: Gl,
}

impl Pass for AmbientPass {
    const INFO: PassInfo = PassInfo {
        name: "ambient",
        about: "the ambient term, ambient · albedo · ambient occlusion, and the background",
        timed: true,
        programs: &[&AMBIENT],
        views: &[ViewDesc {
            name: "ambient",
            about: "the ambient term alone (no lights, no environment): ambient · albedo · occlusion, tone-mapped",
            show: Show::AmbientAlone,
        }],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(AmbientPass { gl: gl.clone() })
    }
}

/// The ambient term, with or without the SSAO result (`SSAO`), its material from where
/// `MATERIAL` says; or (`ZERO 1`) no ambient light at all: zero on the objects' pixels,
/// nothing read.
static AMBIENT: Shader = Shader::fullscreen("ambient", "ambient.frag").varying(&[
    super::shared::SSAO,
    Define::flag("ZERO"),
    MATERIAL,
]);

impl AmbientPass {
    /// Clears `target` to `background` and writes the ambient term on every object's pixels,
    /// darkened by `ssao` (the SSAO pass's half-resolution result, and its radius) when it ran.
    pub fn draw(
        &self,
        programs: &Programs,
        objects: &ObjectDraws,
        target: &Framebuffer,
        ssao: Option<(&Texture, f32)>,
        ambient: Vec3,
        background: Vec3,
    ) -> Result<()> {
        let b = background;
        target.clear(&[Clear::Color(0, [b.x, b.y, b.z, 1.0])]);
        if ambient == Vec3::ZERO {
            // An environment's light replaces the flat ambient term: the objects' pixels are
            // 0 · albedo · occlusion = 0, written in one draw over every covered pixel instead
            // of a draw per object reading the G-buffer and the maps (the same bytes).
            let program = programs.get(AMBIENT.variant(&[0, 1, 1]))?;
            program.bind();
            DrawState {
                stencil: StencilTest::Covered,
                ..Default::default()
            }
            .apply(&self.gl);
            objects.quad.draw();
            return Ok(());
        }
        objects.by_material(|material, keep| {
            let key = AMBIENT.variant(&[i32::from(ssao.is_some()), 0, material]);
            let program = programs.get(key)?;
            let p = &*program;
            p.bind();
            objects.gbuffer.bind(p);
            p.set_vec3("u_ambient", ambient);
            super::shared::bind_ao(p, ssao, &objects.view);
            objects.draw_srgb_where(&self.gl, p, Blend::Replace, false, keep);
            Ok(())
        })
    }
}
