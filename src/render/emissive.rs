//! Emitted light (glTF's emissive materials): each emitting object drawn again, as geometry,
//! into the luminance buffer after the lights — depth-tested against the G-buffer's depth
//! (shared by the luminance framebuffer) so only its visible pixels receive it, added ONE/ONE,
//! unshadowed. Objects that emit nothing cost nothing; without any, the pass draws nothing.

use super::{Pass, PassInfo, Programs, Shader};
use crate::error::Result;
use crate::gl::{Blend, DepthTest, DrawState, Framebuffer, Gl};
use glam::Mat4;

/// The emissive pass (it draws into the lighting pass's luminance buffer).
pub struct EmissivePass {
    gl: Gl,
}

impl Pass for EmissivePass {
    const INFO: PassInfo = PassInfo {
        name: "emissive",
        about: "emitted light of glTF emissive materials, added unshadowed into the luminance",
        timed: true,
        programs: &[&EMISSIVE],
        views: &[],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(EmissivePass { gl: gl.clone() })
    }
}

impl EmissivePass {
    /// Adds every emitting object's emitted radiance on its visible pixels of `target`, whose
    /// depth buffer is the G-buffer's. Returns how many objects were drawn.
    pub fn draw(
        &self,
        programs: &Programs,
        scene: &super::GpuScene,
        target: &Framebuffer,
        view_projection: &Mat4,
    ) -> Result<usize> {
        let emitting = scene
            .objects
            .iter()
            .filter_map(|o| Some((o, o.emissive.as_ref()?)));
        let program = programs.get(EMISSIVE.plain())?;
        let p = &*program;
        let mut drawn = 0;
        for (object, emissive) in emitting {
            if drawn == 0 {
                target.bind();
                p.bind();
                p.set_mat4("u_view_projection", view_projection);
            }
            DrawState {
                depth_test: DepthTest::LessEqual,
                depth_write: false,
                blend: Blend::Additive,
                front_face: object.front_face,
                cull: object.cull(),
                ..Default::default()
            }
            .apply(&self.gl);
            p.set_mat4("u_model", &object.model);
            p.set_mat3("u_normal_matrix", &object.normal_matrix);
            p.texture("u_emissive", emissive);
            object.bind_alpha(p);
            object.mesh.draw();
            drawn += 1;
        }
        Ok(drawn)
    }
}

/// Emitting objects drawn again, their emitted radiance added.
static EMISSIVE: Shader = Shader::new("emissive", "gbuffer.vert", "emissive.frag");
