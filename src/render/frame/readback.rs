//! Reading a frame's buffers back to the CPU, rows top-down.

use super::{Renderer, View};
use crate::error::Result;
use crate::gl::{self, Framebuffer};
use crate::render::GpuScene;
use crate::scene::RenderSettings;

impl Renderer {
    /// The luminance buffer at the image's size: with supersampling, each pixel the mean of
    /// its k x k samples.
    pub(super) fn read_luminance_resolved(&self, s: &RenderSettings) -> image::Rgba32FImage {
        let k = s.aa.factor();
        let full = self.read_luminance(s.width * k, s.height * k);
        if k == 1 {
            return full;
        }
        let n = (k * k) as f32;
        image::Rgba32FImage::from_fn(s.width, s.height, |x, y| {
            let mut sum = [0f32; 4];
            for j in 0..k {
                for i in 0..k {
                    let p = full.get_pixel(x * k + i, y * k + j);
                    for c in 0..4 {
                        sum[c] += p[c];
                    }
                }
            }
            image::Rgba(sum.map(|v| v / n))
        })
    }

    /// The luminance buffer as the last pass left it, at `w` x `h` (the frame's own size
    /// without supersampling), rows top-down: after a BRDF term view, that term's values.
    pub fn read_luminance(&self, w: u32, h: u32) -> image::Rgba32FImage {
        let mut luminance = vec![0f32; (w * h * 4) as usize];
        self.passes.lighting.framebuffer().read(
            0,
            glow::RGBA,
            glow::FLOAT,
            bytemuck::cast_slice_mut(&mut luminance),
        );
        image::Rgba32FImage::from_raw(w, h, gl::flip_rows(&luminance, w as usize * 4))
            .expect("sized")
    }

    /// Reads back the one-channel output `name` of the last frame (e.g. `"ao"`, the SSAO
    /// buffer), rows top-down, if a pass made it.
    pub fn read_output(
        &self,
        name: &str,
    ) -> Option<image::ImageBuffer<image::Luma<f32>, Vec<f32>>> {
        let t = self.passes.output(name)?;
        let (w, h) = (t.width(), t.height());
        let v = t.read_f32(glow::RED, 1);
        image::ImageBuffer::from_raw(w, h, gl::flip_rows(&v, w as usize))
    }

    /// The data outputs of `view` ([`crate::render::data::Data`]): per pixel of the image
    /// (one sample at its centre, whatever the antialiasing) the depth along the view axis,
    /// the world normal and the object's index + 1. Drawn on their own, not part of a frame.
    pub fn render_data(
        &mut self,
        scene: &GpuScene,
        view: &View,
    ) -> Result<crate::render::data::Data> {
        let s = &view.settings;
        s.validate()?;
        view.camera.validate()?;
        let aspect = s.width as f32 / s.height as f32;
        let matrices = (view.camera.view(), view.camera.projection(aspect));
        self.passes
            .data
            .draw(&self.programs, scene, matrices, (s.width, s.height))
    }

    /// Reads back the G-buffer's two layers (rows top-down), for tests and teaching views.
    pub fn read_gbuffer(&self) -> (image::Rgba32FImage, image::Rgba32FImage) {
        let fb = self.passes.gbuffer.targets.framebuffer();
        let (w, h) = (fb.width(), fb.height());
        let read = |i| {
            let mut v = vec![0f32; (w * h * 4) as usize];
            fb.read(i, glow::RGBA, glow::FLOAT, bytemuck::cast_slice_mut(&mut v));
            image::Rgba32FImage::from_raw(w, h, gl::flip_rows(&v, w as usize * 4)).expect("sized")
        };
        (read(0), read(1))
    }
}

pub(super) fn read_rgba8(fb: &Framebuffer, w: u32, h: u32) -> image::RgbaImage {
    let mut pixels = vec![0u8; (w * h * 4) as usize];
    fb.read(0, glow::RGBA, glow::UNSIGNED_BYTE, &mut pixels);
    image::RgbaImage::from_raw(w, h, gl::flip_rows(&pixels, w as usize * 4)).expect("sized")
}
