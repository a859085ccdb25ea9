//! Pass 1: the G-buffer. Every object is drawn once; each pixel keeps the nearest surface's
//! world position, normal (normal map applied) and uv, and the stencil keeps which object it was.

use super::GpuScene;
use super::Shaders;
use crate::error::Result;
use crate::gl::{DrawState, Framebuffer, Gl, Program, StencilTest, Texture, TextureDesc};
use glam::Mat4;
use glow::HasContext;

/// The G-buffer targets: layer a = (position.xyz, normal.x), layer b = (normal.yz, uv),
/// and a depth-stencil texture (the stencil holds object index + 1; 0 is background).
pub struct GBuffer {
    /// RGBA32F: position.xyz, normal.x.
    pub layer_a: Texture,
    /// RGBA32F: normal.y, normal.z, uv.x, uv.y.
    pub layer_b: Texture,
    /// DEPTH24_STENCIL8, shared with the luminance buffer for stencil-tested lighting.
    pub depth_stencil: Texture,
    framebuffer: Framebuffer,
}

impl GBuffer {
    fn new(gl: &Gl, width: u32, height: u32) -> Result<Self> {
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
        let framebuffer = Framebuffer::new(
            gl,
            &[&layer_a, &layer_b],
            Some((&depth_stencil, glow::DEPTH_STENCIL_ATTACHMENT)),
        )?;
        Ok(GBuffer {
            layer_a,
            layer_b,
            depth_stencil,
            framebuffer,
        })
    }

    /// The framebuffer, for reading layers back.
    pub fn framebuffer(&self) -> &Framebuffer {
        &self.framebuffer
    }
}

/// The G-buffer pass: its program and its targets.
pub struct GBufferPass {
    gl: Gl,
    program: Program,
    /// The targets, at the current frame size.
    pub targets: GBuffer,
}

impl GBufferPass {
    /// Compiles the program and allocates targets of `width` x `height`.
    pub fn new(gl: &Gl, shaders: &Shaders, width: u32, height: u32) -> Result<Self> {
        Ok(GBufferPass {
            program: Self::compile(gl, shaders)?,
            gl: gl.clone(),
            targets: GBuffer::new(gl, width, height)?,
        })
    }

    /// Compiles the pass's program.
    pub fn compile(gl: &Gl, shaders: &Shaders) -> Result<Program> {
        let program = shaders.program(gl, "gbuffer.vert", "gbuffer.frag")?;
        program.bind();
        program.set_i32("u_normal_map", 0);
        Ok(program)
    }

    /// Replaces the program (shader reloading).
    pub fn set_program(&mut self, program: Program) {
        self.program = program;
    }

    /// Reallocates the targets if the size changed.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        if (self.targets.layer_a.width(), self.targets.layer_a.height()) != (width, height) {
            self.targets = GBuffer::new(&self.gl, width, height)?;
        }
        Ok(())
    }

    /// Draws every object. Depth test LEQUAL, no culling (double-sided meshes must show).
    pub fn draw(&self, scene: &GpuScene, view_projection: &Mat4) {
        let gl = &self.gl;
        self.targets.framebuffer.bind();
        crate::gl::prepare_clear(gl);
        // SAFETY: clearing the bound framebuffer.
        unsafe {
            gl.clear_buffer_f32_slice(glow::COLOR, 0, &[0.0; 4]);
            gl.clear_buffer_f32_slice(glow::COLOR, 1, &[0.0; 4]);
            gl.clear_buffer_depth_stencil(glow::DEPTH_STENCIL, 0, 1.0, 0);
        }
        self.program.bind();
        self.program.set_mat4("u_view_projection", view_projection);
        for (i, object) in scene.objects.iter().enumerate() {
            DrawState {
                depth_test: Some(glow::LEQUAL),
                depth_write: true,
                stencil: StencilTest::Write(i as u8 + 1),
                ..Default::default()
            }
            .apply(gl);
            self.program.set_mat4("u_model", &object.model);
            self.program
                .set_mat3("u_normal_matrix", &object.normal_matrix);
            object.normal.bind(0);
            object.mesh.draw();
        }
    }
}
