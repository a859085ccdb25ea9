//! The ambient term: the luminance buffer cleared to the ambient colour (the background), then
//! `ambient · albedo · occlusion · ssao` written once on every object's pixels, unshadowed —
//! the paper's flat ambient, darkened by each object's AO map and, when it is on, by the SSAO
//! pass. Drawn once per object with a stencil test, so that object's maps are the ones bound.

use super::gpu_scene::ObjectDraws;
use super::{Pass, PassInfo, ProgramDesc, Programs, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{Blend, Clear, Framebuffer, Gl, Texture};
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
        programs: &[
            ProgramDesc::fullscreen("ambient", "ambient.frag"),
            ProgramDesc::fullscreen_with("ambient_ssao", "ambient.frag", &["SSAO 1"]),
        ],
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

impl AmbientPass {
    /// The program it draws with, as SSAO ran or not.
    pub fn program(ssao: bool) -> &'static str {
        super::ssao::with_ssao(ssao, "ambient", "ambient_ssao")
    }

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
    ) {
        let b = background;
        target.clear(&[Clear::Color(0, [b.x, b.y, b.z, 1.0])]);
        let p = programs.get(Self::program(ssao.is_some()));
        p.bind();
        objects.gbuffer.bind(p);
        p.set_vec3("u_ambient", ambient);
        super::ssao::bind_result(p, ssao, &objects.view);
        objects.draw(&self.gl, p, Blend::Replace);
    }
}
