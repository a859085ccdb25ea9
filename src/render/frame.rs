//! One frame, start to end. This is the only place that knows the order of the passes.

use super::gbuffer::GBufferPass;
use super::inspect::{Inputs, Inspect, InspectPass};
use super::lighting::LightingPass;
use super::lighting::{LightFrame, LightShadow, LOOP_LIGHTS};
use super::shadow::{plan, ShadowPass, ShadowProjection};
use super::tonemap::TonemapPass;
use super::{GpuScene, Shaders};
use crate::error::{Error, Result};
use crate::gl::{self, FullscreenTriangle, Gl};
use crate::scene::{Camera, Light, LightingMode, RenderSettings, Scene};
use glow::HasContext;

/// What to render a [`GpuScene`] with: camera, settings and the lights of this frame.
#[derive(Clone, Debug)]
pub struct View {
    /// The camera.
    pub camera: Camera,
    /// Size, exposure, gamma, ambient, shadow map size.
    pub settings: RenderSettings,
    /// This frame's lights.
    pub lights: Vec<Light>,
}

impl View {
    /// The scene's own camera and settings, with its lights at time `t` seconds.
    pub fn of(scene: &Scene, t: f32) -> Self {
        View {
            camera: scene.camera,
            settings: scene.render,
            lights: scene.lights_at(t),
        }
    }
}

/// A rendered frame read back from the GPU, rows top-down.
pub struct Frame {
    /// The final 8-bit image.
    pub image: image::RgbaImage,
    /// The luminance buffer before tone mapping: linear radiance, alpha 1.
    pub luminance: image::Rgba32FImage,
}

/// Wall-clock seconds spent in each pass of a frame (see [`Renderer::draw_timed`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassTimes {
    /// Resizing targets, if the size changed.
    pub setup: f64,
    /// The G-buffer pass.
    pub gbuffer: f64,
    /// Clearing the luminance buffer and the ambient term.
    pub ambient: f64,
    /// All shadow passes.
    pub shadow: f64,
    /// All lighting passes.
    pub lighting: f64,
    /// The tone-mapping pass.
    pub tonemap: f64,
}

impl PassTimes {
    /// The whole frame.
    pub fn total(&self) -> f64 {
        self.setup + self.gbuffer + self.ambient + self.shadow + self.lighting + self.tonemap
    }
}

/// The renderer: every pass, sharing one GL context.
pub struct Renderer {
    gl: Gl,
    quad: FullscreenTriangle,
    gbuffer: GBufferPass,
    shadow: ShadowPass,
    lighting: LightingPass,
    tonemap: TonemapPass,
    inspect: InspectPass,
}

/// A teaching view, rendered: the picture and a one-line caption (e.g. the false colour's range).
pub struct Inspected {
    /// The picture, rows top-down.
    pub image: image::RgbaImage,
    /// What it shows.
    pub caption: String,
}

impl Renderer {
    /// Compiles every pass's program. The context must be current and GL 3.3 core or later.
    pub fn new(gl: Gl) -> Result<Self> {
        Self::with_shaders(gl, &Shaders::builtin())
    }

    /// As [`Renderer::new`], with the given shader sources.
    pub fn with_shaders(gl: Gl, shaders: &Shaders) -> Result<Self> {
        let gbuffer = GBufferPass::new(&gl, shaders, 1, 1)?;
        let lighting = LightingPass::new(&gl, shaders, &gbuffer.targets)?;
        let renderer = Renderer {
            quad: FullscreenTriangle::new(&gl)?,
            shadow: ShadowPass::new(&gl, shaders)?,
            tonemap: TonemapPass::new(&gl, shaders)?,
            inspect: InspectPass::new(&gl, shaders)?,
            gbuffer,
            lighting,
            gl,
        };
        gl::check_error(&renderer.gl, "creating the renderer")?;
        Ok(renderer)
    }

    /// Recompiles every pass's programs from `shaders`. All are compiled before any is
    /// replaced: on an error (returned, with the file and line) the last good programs stay.
    pub fn reload_shaders(&mut self, shaders: &Shaders) -> Result<()> {
        let gbuffer = GBufferPass::compile(&self.gl, shaders)?;
        let shadow = ShadowPass::compile(&self.gl, shaders)?;
        let lighting = LightingPass::compile(&self.gl, shaders)?;
        let lighting_loop = LightingPass::compile_loop(&self.gl, shaders)?;
        let tonemap = TonemapPass::compile(&self.gl, shaders)?;
        let inspect = InspectPass::compile(&self.gl, shaders)?;
        self.gbuffer.set_program(gbuffer);
        self.shadow.set_programs(shadow);
        self.lighting.set_programs(lighting);
        self.lighting.set_loop_program(lighting_loop);
        self.tonemap.set_program(tonemap);
        self.inspect.set_program(inspect);
        Ok(())
    }

    /// Turns the per-object scissor of the lighting passes on or off (on by default; the
    /// output is the same either way, only the time differs — `pbr-gl bench --objects`).
    pub fn set_object_scissor(&mut self, on: bool) {
        self.lighting.scissor = on;
    }

    /// Makes the lighting passes draw the bench's floor — the same texture reads and blending,
    /// none of the shading math — instead of the lighting (`pbr-gl bench`).
    pub fn set_floor(&mut self, on: bool) {
        self.lighting.floor = on;
    }

    /// The GL handle.
    pub fn gl(&self) -> &Gl {
        &self.gl
    }

    /// Uploads a scene's meshes and maps.
    pub fn upload(&self, scene: &Scene) -> Result<GpuScene> {
        GpuScene::new(&self.gl, scene)
    }

    /// Renders one frame into the renderer's targets (nothing is read back, nothing tone-mapped).
    pub fn draw(&mut self, scene: &GpuScene, view: &View) -> Result<()> {
        self.draw_timed(scene, view, None)
    }

    /// As [`Renderer::draw`], and with `times`, waits for the GPU (`glFinish`) after each pass
    /// and adds its wall-clock duration there. Timer queries are not used: llvmpipe's are wrong.
    pub fn draw_timed(
        &mut self,
        scene: &GpuScene,
        view: &View,
        mut times: Option<&mut PassTimes>,
    ) -> Result<()> {
        let s = &view.settings;
        if s.width == 0 || s.height == 0 {
            return Err(Error::Invalid {
                what: "size",
                message: format!(
                    "{}x{}: width and height must be at least 1",
                    s.width, s.height
                ),
            });
        }
        self.gbuffer.resize(s.width, s.height, s.material_layer)?;
        self.lighting.resize(&self.gbuffer.targets)?;
        let gl = self.gl.clone();
        let mut clock = std::time::Instant::now();
        let mut lap = |slot: fn(&mut PassTimes) -> &mut f64, times: &mut Option<&mut PassTimes>| {
            if let Some(t) = times.as_deref_mut() {
                // SAFETY: glFinish has no preconditions.
                unsafe { gl.finish() };
                let now = std::time::Instant::now();
                *slot(t) += (now - clock).as_secs_f64();
                clock = now;
            }
        };
        lap(|t| &mut t.setup, &mut times);

        // 1. G-buffer.
        let aspect = s.width as f32 / s.height as f32;
        let view_projection = view.camera.projection(aspect) * view.camera.view();
        self.gbuffer.draw(scene, &view_projection);
        lap(|t| &mut t.gbuffer, &mut times);

        // 2. Ambient once, then per light: shadow pass, lighting pass (added).
        let g = &self.gbuffer.targets;
        self.lighting
            .draw_ambient(scene, g, s.ambient, &view_projection, &self.quad);
        lap(|t| &mut t.ambient, &mut times);
        let frame = LightFrame {
            scene,
            gbuffer: g,
            camera_position: view.camera.eye(),
            view_projection,
            quad: &self.quad,
        };
        let planned: Vec<(Light, ShadowProjection)> = view
            .lights
            .iter()
            .map(|l| (*l, plan(l, scene.center, scene.radius)))
            .collect();
        let (looped, single): (Vec<_>, Vec<_>) = match s.lighting {
            // Cube-map lights keep their own passes; the rest are looped over, 16 per pass.
            LightingMode::SinglePass => planned
                .into_iter()
                .partition(|(_, p)| !matches!(p, ShadowProjection::Cube { .. })),
            LightingMode::PerLight => (Vec::new(), planned),
        };
        if !looped.is_empty() {
            // One map size for the whole array: the largest any of these lights asks for.
            let size = looped
                .iter()
                .map(|(l, _)| l.shadow_map_size.unwrap_or(s.shadow.map_size))
                .max()
                .unwrap_or(s.shadow.map_size);
            let layers = looped
                .iter()
                .filter(|(_, p)| matches!(p, ShadowProjection::Map { .. }))
                .count();
            self.shadow.array(size, layers.min(LOOP_LIGHTS) as u32)?;
            for batch in looped.chunks(LOOP_LIGHTS) {
                let mut lights = Vec::with_capacity(batch.len());
                let mut layer = 0;
                for (light, projection) in batch {
                    let shadow = match projection {
                        ShadowProjection::Map {
                            view_projection, ..
                        } => {
                            self.shadow
                                .draw_layer(scene, view_projection, layer, &s.shadow);
                            layer += 1;
                            Some((*view_projection, layer - 1))
                        }
                        _ => None,
                    };
                    lights.push((*light, shadow));
                }
                lap(|t| &mut t.shadow, &mut times);
                self.lighting.draw_lights(
                    &frame,
                    &lights,
                    self.shadow.array_ref(),
                    &s.shadow,
                    size,
                );
                lap(|t| &mut t.lighting, &mut times);
            }
        }
        for (light, projection) in &single {
            let size = light.shadow_map_size.unwrap_or(s.shadow.map_size);
            self.shadow.draw(scene, projection, size, &s.shadow)?;
            lap(|t| &mut t.shadow, &mut times);
            let shadow = LightShadow {
                projection: *projection,
                map: matches!(projection, ShadowProjection::Map { .. })
                    .then(|| self.shadow.map_ref(size))
                    .flatten(),
                cube: matches!(projection, ShadowProjection::Cube { .. })
                    .then(|| self.shadow.cube_ref(size))
                    .flatten(),
                size,
                settings: s.shadow,
            };
            self.lighting.draw_light(&frame, light, &shadow);
            lap(|t| &mut t.lighting, &mut times);
        }
        gl::check_error(&self.gl, "drawing the frame")
    }

    /// The final pass alone, into its 8-bit target (for timing; `render` also reads back).
    pub fn tonemap(&mut self, settings: &RenderSettings) -> Result<()> {
        self.tonemap.draw(
            &self.lighting.luminance,
            settings.exposure,
            settings.gamma,
            &self.quad,
        )?;
        Ok(())
    }

    /// Renders one frame and reads back the 8-bit image and the luminance buffer.
    pub fn render(&mut self, scene: &GpuScene, view: &View) -> Result<Frame> {
        self.draw(scene, view)?;
        let s = &view.settings;
        let luminance = self.read_luminance(s.width, s.height);
        // 3. Tone map.
        let fb = self
            .tonemap
            .draw(&self.lighting.luminance, s.exposure, s.gamma, &self.quad)?;
        let image = read_rgba8(fb, s.width, s.height);
        gl::check_error(&self.gl, "reading the frame back")?;
        Ok(Frame { image, luminance })
    }

    /// Renders one of the teaching views ([`Inspect`]) of `view` and reads it back.
    pub fn inspect(&mut self, scene: &GpuScene, view: &View, what: Inspect) -> Result<Inspected> {
        let (w, h) = (view.settings.width, view.settings.height);
        let (caption, range) = {
            let (_, caption, range) = self.present(scene, view, what)?;
            (caption, range)
        };
        let fb = match what {
            Inspect::Final | Inspect::Light(_) => self.tonemap.framebuffer(),
            _ => self.inspect.framebuffer(),
        }
        .expect("present drew into it");
        let mut image = read_rgba8(fb, w, h);
        if let Some(range) = range {
            super::legend::label(&mut image, range);
        }
        Ok(Inspected { image, caption })
    }

    /// Renders the teaching view `what` (or the final image) into a framebuffer of the view's
    /// size, for a window to show or a caller to read back. Returns it, a caption, and for the
    /// false-colour view its log10 range.
    pub fn present(
        &mut self,
        scene: &GpuScene,
        view: &View,
        what: Inspect,
    ) -> Result<(&crate::gl::Framebuffer, String, Option<glam::Vec2>)> {
        let light = |k: usize| {
            view.lights.get(k).copied().ok_or_else(|| Error::Invalid {
                what: "light",
                message: format!(
                    "light {k} does not exist: this view has {} light(s), numbered from 0",
                    view.lights.len()
                ),
            })
        };
        // The G-buffer and material views read the paper's layout (uv in layer b).
        let mut bare = View {
            lights: Vec::new(),
            ..view.clone()
        };
        bare.settings.material_layer = false;
        let s = view.settings;
        Ok(match what {
            Inspect::Final => {
                self.draw(scene, view)?;
                let caption = format!("final image, {} light(s)", view.lights.len());
                (self.tonemap_fb(&s)?, caption, None)
            }
            Inspect::Light(k) => {
                let mut alone = View {
                    lights: vec![light(k)?],
                    ..view.clone()
                };
                alone.settings.ambient = glam::Vec3::ZERO;
                self.draw(scene, &alone)?;
                let caption = format!("light {k} alone (no ambient), tone-mapped");
                (self.tonemap_fb(&s)?, caption, None)
            }
            Inspect::Luminance => {
                self.draw(scene, view)?;
                let range = luminance_range(&self.read_luminance(s.width, s.height));
                let caption = format!(
                    "luminance (Rec. 709 Y), log colour scale from {:.3e} (blue) to {:.3e} (red)",
                    10f32.powf(range.x),
                    10f32.powf(range.y)
                );
                (
                    self.draw_inspect(scene, &bare, what, None, range, 0)?,
                    caption,
                    Some(range),
                )
            }
            Inspect::Shadow(k) => {
                let l = light(k)?;
                self.draw(scene, &bare)?;
                let (near, far) = match plan(&l, scene.center, scene.radius) {
                    ShadowProjection::Map { near, far, .. } => (near, far),
                    ShadowProjection::None => {
                        return Err(Error::Invalid {
                            what: "view",
                            message: format!("light {k} casts no shadow (shadow = false)"),
                        })
                    }
                    ShadowProjection::Cube { .. } => {
                        return Err(Error::Invalid {
                            what: "view",
                            message: format!(
                                "light {k} uses a cube shadow map; the shadow view shows 2D maps"
                            ),
                        })
                    }
                };
                let size = l.shadow_map_size.unwrap_or(s.shadow.map_size);
                self.shadow.draw(
                    scene,
                    &plan(&l, scene.center, scene.radius),
                    size,
                    &s.shadow,
                )?;
                let caption = format!(
                    "shadow map of light {k}: distance from the light, near {near:.2} = white, far {far:.2} = black"
                );
                let nf = Some(glam::Vec2::new(near, far));
                (
                    self.draw_inspect(scene, &bare, what, nf, glam::Vec2::ZERO, size)?,
                    caption,
                    None,
                )
            }
            _ => {
                self.draw(scene, &bare)?;
                let caption = format!("{} (G-buffer / materials as sampled)", what.name());
                (
                    self.draw_inspect(scene, &bare, what, None, glam::Vec2::ZERO, 0)?,
                    caption,
                    None,
                )
            }
        })
    }

    fn tonemap_fb(&mut self, s: &RenderSettings) -> Result<&crate::gl::Framebuffer> {
        self.tonemap
            .draw(&self.lighting.luminance, s.exposure, s.gamma, &self.quad)
    }

    fn read_luminance(&self, w: u32, h: u32) -> image::Rgba32FImage {
        let mut luminance = vec![0f32; (w * h * 4) as usize];
        self.lighting.framebuffer().read(
            0,
            glow::RGBA,
            glow::FLOAT,
            bytemuck::cast_slice_mut(&mut luminance),
        );
        image::Rgba32FImage::from_raw(w, h, crate::gl::flip_rows(&luminance, w as usize * 4))
            .expect("sized")
    }

    fn draw_inspect(
        &mut self,
        scene: &GpuScene,
        view: &View,
        what: Inspect,
        near_far: Option<glam::Vec2>,
        range: glam::Vec2,
        shadow_size: u32,
    ) -> Result<&crate::gl::Framebuffer> {
        let size = if shadow_size == 0 {
            view.settings.shadow.map_size
        } else {
            shadow_size
        };
        let shadow = self.shadow.map(size)?;
        let s = &view.settings;
        let vp = view.camera.projection(s.width as f32 / s.height as f32) * view.camera.view();
        let inputs = Inputs {
            gbuffer: &self.gbuffer.targets,
            luminance: &self.lighting.luminance,
            shadow,
            shadow_near_far: near_far.unwrap_or(glam::Vec2::new(0.1, 100.0)),
            range,
        };
        self.inspect.draw(what, scene, &inputs, &vp, &self.quad)
    }

    /// Reads back the G-buffer's two layers (rows top-down), for tests and teaching views.
    pub fn read_gbuffer(&self) -> (image::Rgba32FImage, image::Rgba32FImage) {
        let fb = self.gbuffer.targets.framebuffer();
        let (w, h) = (fb.width(), fb.height());
        let read = |i| {
            let mut v = vec![0f32; (w * h * 4) as usize];
            fb.read(i, glow::RGBA, glow::FLOAT, bytemuck::cast_slice_mut(&mut v));
            image::Rgba32FImage::from_raw(w, h, crate::gl::flip_rows(&v, w as usize * 4))
                .expect("sized")
        };
        (read(0), read(1))
    }
}

fn read_rgba8(fb: &crate::gl::Framebuffer, w: u32, h: u32) -> image::RgbaImage {
    let mut pixels = vec![0u8; (w * h * 4) as usize];
    fb.read(0, glow::RGBA, glow::UNSIGNED_BYTE, &mut pixels);
    image::RgbaImage::from_raw(w, h, crate::gl::flip_rows(&pixels, w as usize * 4)).expect("sized")
}

/// The log10 range of the Rec. 709 luminance over the pixels that have any: the 1st and 99th
/// percentiles, so a few extreme pixels do not wash out the scale.
pub fn luminance_range(lum: &image::Rgba32FImage) -> glam::Vec2 {
    let mut logs: Vec<f32> = lum
        .pixels()
        .map(|p| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2])
        .filter(|y| *y > 0.0 && y.is_finite())
        .map(f32::log10)
        .collect();
    if logs.is_empty() {
        return glam::Vec2::new(-1.0, 0.0);
    }
    logs.sort_by(f32::total_cmp);
    let at = |q: f32| logs[((logs.len() - 1) as f32 * q).round() as usize];
    let (lo, hi) = (at(0.01), at(0.99));
    glam::Vec2::new(lo, if hi > lo { hi } else { lo + 1.0 })
}
