//! Pass 1: the G-buffer. Every object is drawn once; each pixel keeps the nearest surface's
//! world position, normal (normal map applied) and uv, and the stencil keeps which object it was.

use super::{Define, GpuScene, Pass, PassInfo, Programs, Shader, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{Clear, DrawState, Gl, StencilTest};
use crate::scene::GBufferLayout;
use glam::Mat4;

use super::shared::{by_mesh_group, draw_meshes, GBuffer};

/// The G-buffer pass: its targets (its programs are in [`Programs`]).
pub struct GBufferPass {
    gl: Gl,
    /// The targets, at the current frame size.
    pub targets: GBuffer,
}

impl Pass for GBufferPass {
    /// Two programs rather than a branch: on llvmpipe even an untaken uniform branch with texture
    /// reads cost the paper's G-buffer pass ~50% more (measured with `pbr-gl bench`).
    const INFO: PassInfo = PassInfo {
        name: "gbuffer",
        about: "objects → world position, normal (normal map applied) and uv per pixel",
        timed: true,
        programs: &[&GBUFFER],
        views: &[
            ViewDesc {
                name: "position",
                about: "G-buffer world position, scaled to the scene's bounds",
                show: Show::Surface(1),
            },
            ViewDesc {
                name: "normal",
                about: "G-buffer normal, normal map applied, n/2 + 1/2",
                show: Show::Surface(2),
            },
            ViewDesc {
                name: "uv",
                about: "G-buffer texture coordinates, fract(uv)",
                show: Show::Surface(3),
            },
            ViewDesc {
                name: "albedo",
                about: "albedo as the lighting pass samples it",
                show: Show::Surface(4),
            },
            ViewDesc {
                name: "metalness",
                about: "metalness as sampled",
                show: Show::Surface(5),
            },
            ViewDesc {
                name: "roughness",
                about: "roughness as sampled",
                show: Show::Surface(6),
            },
            ViewDesc {
                name: "occlusion",
                about: "the objects' ambient-occlusion maps as sampled",
                show: Show::Surface(7),
            },
        ],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(GBufferPass {
            gl: gl.clone(),
            targets: GBuffer::new(gl, 1, 1, GBufferLayout::Paper)?,
        })
    }
}

/// The objects into the G-buffer, in the paper's layout or with the material layer; opaque
/// objects with a program that cannot discard (`COVERAGE 0`), constant materials with one that
/// samples no map (`MATERIAL 0`, gbuffer.glsl), as [`by_mesh_group`] draws them.
static GBUFFER: Shader = Shader::new("gbuffer", "gbuffer.vert", "gbuffer.frag").varying(&[
    Define::flag("MATERIAL_LAYER"),
    Define::flag("COVERAGE"),
    Define::flag("MATERIAL"),
]);

impl GBufferPass {
    /// Reallocates the targets if the size or the layout changed.
    pub fn resize(&mut self, width: u32, height: u32, layout: GBufferLayout) -> Result<()> {
        let t = &self.targets;
        if (t.layer_a.width(), t.layer_a.height(), t.layout()) != (width, height, layout) {
            self.targets = GBuffer::new(&self.gl, width, height, layout)?;
        }
        Ok(())
    }

    /// Draws every object, front to back from `eye`. Depth test LEQUAL; back faces are culled
    /// only for single-sided (glTF) materials, since OBJ meshes are often open and must show
    /// from behind.
    pub fn draw(
        &self,
        programs: &Programs,
        scene: &GpuScene,
        view_projection: &Mat4,
        eye: glam::Vec3,
    ) -> Result<()> {
        let mut clears = vec![
            Clear::Color(0, [0.0; 4]),
            Clear::Color(1, [0.0; 4]),
            Clear::DepthStencil(1.0, 0),
        ];
        if self.targets.layer_c.is_some() {
            clears.push(Clear::Color(2, [0.0; 4]));
        }
        self.targets.framebuffer().clear(&clears);
        let layer = i32::from(self.targets.layout() == GBufferLayout::MaterialLayer);
        by_mesh_group(scene, false, |g, in_group| {
            let key = GBUFFER.variant(&[layer, i32::from(g.cut), i32::from(g.sampled)]);
            let program = programs.get(key)?;
            let program = &*program;
            program.bind();
            program.set_mat4("u_view_projection", view_projection);
            draw_meshes(
                &self.gl,
                scene,
                eye,
                program,
                DrawState::default(),
                |i, state| {
                    // Past 255 objects only the material layer is drawn (frame/mod.rs), which
                    // needs "covered" alone: the tags then repeat, never 0.
                    state.stencil = StencilTest::Write((i % 255) as u8 + 1);
                    in_group(i)
                },
            );
            Ok(())
        })?;
        Ok(())
    }
}
