//! The data outputs image pipelines use beside the picture (beyond the paper): per pixel the
//! depth along the view axis, the world-space normal and the object's id, at the image's own
//! size — one sample at each pixel's centre, whatever the antialiasing, so an id is never a
//! blend of two objects and a depth never an average across an edge.
//!
//! Drawn only when asked for ([`crate::render::Renderer::render_data`]): `gbuffer.frag`
//! again, with `IDS 1` (the paper's layout, and the object's index + 1 in a third, R32UI
//! target), into this pass's own targets and depth buffer.

use super::{GpuScene, Pass, PassInfo, Programs, Shader};
use crate::error::Result;
use crate::gl::{Clear, DrawState, Framebuffer, Gl, Texture, TextureDesc};
use glam::{Mat4, Vec3};

/// The G-buffer's program with the object's id as a third output.
static DATA: Shader =
    Shader::new("data", "gbuffer.vert", "gbuffer.frag").fixed(&["MATERIAL_LAYER 0", "IDS 1"]);

/// The data of one view, rows top-down, `width` x `height` entries each.
#[derive(Clone, Debug, PartialEq)]
pub struct Data {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Distance along the camera's view axis (the depth a pinhole camera's z measures), in the
    /// scene's units; infinity where no object is.
    pub depth: Vec<f32>,
    /// Unit world-space normal (the normal map applied, facing the camera), zero where no
    /// object is.
    pub normal: Vec<[f32; 3]>,
    /// The object's index in the scene + 1; 0 where no object is.
    pub ids: Vec<u32>,
}

/// The framebuffer and the textures it draws into (kept alive with it; read through it).
struct Targets {
    _layer_a: Texture,
    _layer_b: Texture,
    ids: Texture,
    _depth: Texture,
    framebuffer: Framebuffer,
}

/// The data pass: its targets, at the image's size.
pub struct DataPass {
    gl: Gl,
    targets: Option<Targets>,
}

impl Pass for DataPass {
    const INFO: PassInfo = PassInfo {
        name: "data",
        about: "depth, normal and object id per pixel, at the image's size (when asked for)",
        timed: false,
        programs: &[&DATA],
        views: &[],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(DataPass {
            gl: gl.clone(),
            targets: None,
        })
    }
}

impl DataPass {
    fn fit(&mut self, w: u32, h: u32) -> Result<&Targets> {
        let same = self
            .targets
            .as_ref()
            .is_some_and(|t| (t.ids.width(), t.ids.height()) == (w, h));
        if !same {
            let gl = &self.gl;
            let layer = || {
                Texture::new(
                    gl,
                    TextureDesc::target(glow::RGBA32F, glow::RGBA, glow::FLOAT, w, h),
                    None,
                )
            };
            let (layer_a, layer_b) = (layer()?, layer()?);
            let ids = Texture::new(
                gl,
                TextureDesc::target(glow::R32UI, glow::RED_INTEGER, glow::UNSIGNED_INT, w, h),
                None,
            )?;
            let depth = Texture::new(
                gl,
                TextureDesc::target(
                    glow::DEPTH_COMPONENT32F,
                    glow::DEPTH_COMPONENT,
                    glow::FLOAT,
                    w,
                    h,
                ),
                None,
            )?;
            let framebuffer = Framebuffer::new(
                gl,
                &[&layer_a, &layer_b, &ids],
                Some((&depth, glow::DEPTH_ATTACHMENT)),
            )?;
            self.targets = Some(Targets {
                _layer_a: layer_a,
                _layer_b: layer_b,
                ids,
                _depth: depth,
                framebuffer,
            });
        }
        Ok(self.targets.as_ref().expect("made above"))
    }

    /// Draws every object at `w` x `h` through `view` and `projection` and reads the data
    /// back.
    pub fn draw(
        &mut self,
        programs: &Programs,
        scene: &GpuScene,
        (view, projection): (Mat4, Mat4),
        (w, h): (u32, u32),
    ) -> Result<Data> {
        let gl = self.gl.clone();
        let t = self.fit(w, h)?;
        t.framebuffer.clear(&[
            Clear::Color(0, [0.0; 4]),
            Clear::Color(1, [0.0; 4]),
            Clear::ColorUint(2, [0; 4]),
            Clear::Depth(1.0),
        ]);
        let program = programs.get(DATA.plain())?;
        let p = &*program;
        p.bind();
        p.set_mat4("u_view_projection", &(projection * view));
        let eye = view.inverse().w_axis.truncate();
        super::shared::draw_meshes(&gl, scene, eye, p, DrawState::default(), |i, _| {
            p.set_u32("u_id", i as u32 + 1);
            true
        });
        let read = |i: u32| {
            let mut v = vec![0f32; (w * h * 4) as usize];
            t.framebuffer
                .read(i, glow::RGBA, glow::FLOAT, bytemuck::cast_slice_mut(&mut v));
            crate::gl::flip_rows(&v, w as usize * 4)
        };
        let (a, b) = (read(0), read(1));
        let mut ids = vec![0u32; (w * h) as usize];
        t.framebuffer.read(
            2,
            glow::RED_INTEGER,
            glow::UNSIGNED_INT,
            bytemuck::cast_slice_mut(&mut ids),
        );
        let ids = crate::gl::flip_rows(&ids, w as usize);
        crate::gl::check_error(&gl, "reading the data outputs back")?;
        Ok(decode(w, h, &a, &b, ids, &view))
    }
}

/// The depth and normal of every pixel from the two layers (gbuffer.glsl's layout).
fn decode(w: u32, h: u32, a: &[f32], b: &[f32], ids: Vec<u32>, view: &Mat4) -> Data {
    let n = (w * h) as usize;
    let (mut depth, mut normal) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for (i, id) in ids.iter().enumerate() {
        if *id == 0 {
            depth.push(f32::INFINITY);
            normal.push([0.0; 3]);
            continue;
        }
        let p = Vec3::new(a[i * 4], a[i * 4 + 1], a[i * 4 + 2]);
        let nv = Vec3::new(a[i * 4 + 3], b[i * 4], b[i * 4 + 1]).normalize_or_zero();
        // The view looks down −z.
        depth.push(-view.transform_point3(p).z);
        normal.push(nv.to_array());
    }
    Data {
        width: w,
        height: h,
        depth,
        normal,
        ids,
    }
}
