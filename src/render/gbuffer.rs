//! Pass 1: the G-buffer. Every object is drawn once; each pixel keeps the nearest surface's
//! world position, normal (normal map applied) and uv, and the stencil keeps which object it was.

use super::{Define, GpuScene, Pass, PassInfo, Programs, Shader, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{Clear, DepthTest, DrawState, Framebuffer, Gl, StencilTest, Texture, TextureDesc};
use crate::scene::GBufferLayout;
use glam::Mat4;

/// The G-buffer targets: layer a = (position.xyz, normal.x), layer b = (normal.yz, uv),
/// and a depth-stencil texture (the stencil holds object index + 1; 0 is background).
pub struct GBuffer {
    /// RGBA32F: position.xyz, normal.x.
    pub layer_a: Texture,
    /// RGBA32F: normal.y, normal.z, uv.x, uv.y.
    pub layer_b: Texture,
    /// DEPTH24_STENCIL8, shared with the luminance buffer for stencil-tested lighting.
    pub depth_stencil: Texture,
    /// RGBA16F: albedo, occlusion — only in the material-layer variant (then layer b holds
    /// normal.y, normal.z, roughness, metalness instead of the uv).
    pub layer_c: Option<Texture>,
    /// Unique for each allocation, so that passes sharing these targets notice a new G-buffer
    /// (GL may hand a new texture an old texture's name).
    pub generation: u64,
    framebuffer: Framebuffer,
}

static GENERATION: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl GBuffer {
    fn new(gl: &Gl, width: u32, height: u32, layout: GBufferLayout) -> Result<Self> {
        Self::allocate(gl, width, height, layout).map_err(|e| match e {
            crate::Error::Gl(m) => crate::Error::Gl(format!(
                "the G-buffer at {width}x{height} ({} MiB with the luminance buffer): {m}; \
                 render smaller (--width, --height) or with less supersampling (--aa)",
                (width as u64 * height as u64 * 52).div_ceil(1 << 20)
            )),
            other => other,
        })
    }

    fn allocate(gl: &Gl, width: u32, height: u32, layout: GBufferLayout) -> Result<Self> {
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
        let layer_c = if layout == GBufferLayout::MaterialLayer {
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

    /// Which layout these targets have.
    pub fn layout(&self) -> GBufferLayout {
        if self.layer_c.is_some() {
            GBufferLayout::MaterialLayer
        } else {
            GBufferLayout::Paper
        }
    }

    /// Binds the layers by the names `gbuffer.glsl` reads them by, and tells it the layout.
    pub fn bind(&self, program: &crate::gl::Program) {
        program.texture("u_layer_a", &self.layer_a);
        program.texture("u_layer_b", &self.layer_b);
        if let Some(c) = &self.layer_c {
            program.texture("u_layer_c", c);
        }
        program.set_i32("u_material_layer", self.layer_c.is_some() as i32);
    }
}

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

/// The objects into the G-buffer, in the paper's layout or with the material layer.
static GBUFFER: Shader = Shader::new("gbuffer", "gbuffer.vert", "gbuffer.frag").varying(&[Define {
    name: "MATERIAL_LAYER",
    values: &[0, 1],
}]);

impl GBufferPass {
    /// Reallocates the targets if the size or the layout changed.
    pub fn resize(&mut self, width: u32, height: u32, layout: GBufferLayout) -> Result<()> {
        let t = &self.targets;
        if (t.layer_a.width(), t.layer_a.height(), t.layout()) != (width, height, layout) {
            self.targets = GBuffer::new(&self.gl, width, height, layout)?;
        }
        Ok(())
    }

    /// Draws every object. Depth test LEQUAL; back faces are culled only for single-sided
    /// (glTF) materials, since OBJ meshes are often open and must show from behind.
    pub fn draw(&self, programs: &Programs, scene: &GpuScene, view_projection: &Mat4) -> Result<()> {
        let mut clears = vec![
            Clear::Color(0, [0.0; 4]),
            Clear::Color(1, [0.0; 4]),
            Clear::DepthStencil(1.0, 0),
        ];
        if self.targets.layer_c.is_some() {
            clears.push(Clear::Color(2, [0.0; 4]));
        }
        self.targets.framebuffer.clear(&clears);
        let layer = self.targets.layout() == GBufferLayout::MaterialLayer;
        let program = programs.get(GBUFFER.variant(&[i32::from(layer)]))?;
        let program = &*program;
        program.bind();
        program.set_mat4("u_view_projection", view_projection);
        for (i, object) in scene.objects.iter().enumerate() {
            DrawState {
                depth_test: DepthTest::LessEqual,
                depth_write: true,
                // Past 255 objects only the material layer is drawn (frame.rs), which needs
                // "covered" alone: the tags then repeat, never 0.
                stencil: StencilTest::Write((i % 255) as u8 + 1),
                front_face: object.front_face,
                cull: object.cull(),
                ..Default::default()
            }
            .apply(&self.gl);
            program.set_mat4("u_model", &object.model);
            program.set_mat3("u_normal_matrix", &object.normal_matrix);
            program.texture("u_normal_map", &object.normal);
            object.bind_maps(program);
            object.bind_alpha(program);
            object.mesh.draw();
        }
        Ok(())
    }
}
