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
    /// RGBA16F: albedo, 1 — only in the material-layer variant (then layer b holds
    /// normal.y, normal.z, roughness, metalness instead of the uv).
    pub layer_c: Option<Texture>,
    /// Unique for each allocation, so that passes sharing these targets notice a new G-buffer
    /// (GL may hand a new texture an old texture's name).
    pub generation: u64,
    framebuffer: Framebuffer,
}

static GENERATION: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl GBuffer {
    fn new(gl: &Gl, width: u32, height: u32, material_layer: bool) -> Result<Self> {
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
        let layer_c = if material_layer {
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
}

/// The G-buffer pass: its program and its targets.
pub struct GBufferPass {
    gl: Gl,
    /// (the paper's two layers, the material-layer variant)
    programs: (Program, Program),
    /// The targets, at the current frame size.
    pub targets: GBuffer,
}

impl GBufferPass {
    /// Compiles the program and allocates targets of `width` x `height`.
    pub fn new(gl: &Gl, shaders: &Shaders, width: u32, height: u32) -> Result<Self> {
        Ok(GBufferPass {
            programs: Self::compile(gl, shaders)?,
            gl: gl.clone(),
            targets: GBuffer::new(gl, width, height, false)?,
        })
    }

    /// Compiles the pass's programs: (the paper's layout, the material-layer variant). Two
    /// programs rather than a branch: on llvmpipe even an untaken uniform branch with texture
    /// reads cost the paper's G-buffer pass ~50% more (measured with `pbr-gl bench`).
    pub fn compile(gl: &Gl, shaders: &Shaders) -> Result<(Program, Program)> {
        let make = |define: &str| -> Result<Program> {
            let program = shaders.program_with(gl, "gbuffer.vert", "gbuffer.frag", &[define])?;
            program.bind();
            program.set_i32("u_normal_map", 0);
            program.set_i32("u_albedo", 1);
            program.set_i32("u_metalness", 2);
            program.set_i32("u_roughness", 3);
            Ok(program)
        };
        Ok((make("MATERIAL_LAYER 0")?, make("MATERIAL_LAYER 1")?))
    }

    /// Replaces the programs (shader reloading).
    pub fn set_program(&mut self, programs: (Program, Program)) {
        self.programs = programs;
    }

    /// Reallocates the targets if the size or the layout changed.
    pub fn resize(&mut self, width: u32, height: u32, material_layer: bool) -> Result<()> {
        let t = &self.targets;
        if (t.layer_a.width(), t.layer_a.height(), t.layer_c.is_some())
            != (width, height, material_layer)
        {
            self.targets = GBuffer::new(&self.gl, width, height, material_layer)?;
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
            if self.targets.layer_c.is_some() {
                gl.clear_buffer_f32_slice(glow::COLOR, 2, &[0.0; 4]);
            }
            gl.clear_buffer_depth_stencil(glow::DEPTH_STENCIL, 0, 1.0, 0);
        }
        let material_layer = self.targets.layer_c.is_some();
        let program = if material_layer {
            &self.programs.1
        } else {
            &self.programs.0
        };
        program.bind();
        program.set_mat4("u_view_projection", view_projection);
        for (i, object) in scene.objects.iter().enumerate() {
            DrawState {
                depth_test: Some(glow::LEQUAL),
                depth_write: true,
                stencil: StencilTest::Write(i as u8 + 1),
                ..Default::default()
            }
            .apply(gl);
            program.set_mat4("u_model", &object.model);
            program.set_mat3("u_normal_matrix", &object.normal_matrix);
            object.normal.bind(0);
            if material_layer {
                object.albedo.bind(1);
                object.metalness.bind(2);
                object.roughness.bind(3);
            }
            object.mesh.draw();
        }
    }
}
