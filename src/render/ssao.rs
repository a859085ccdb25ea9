//! Screen-space ambient occlusion (beyond the paper: its first future work). From the G-buffer
//! alone, how much of the hemisphere above each pixel's surface is closed off by nearby
//! geometry; the ambient pass multiplies it into the ambient term (never into the direct
//! lights). Off unless `[render] ssao` turns it on. The method and its choices: `ssao.frag`
//! and docs/frame.md.

use super::shared::GBuffer;
use super::shared::ObjectDraws;
use super::{Pass, PassInfo, ProgramKey, Programs, Shader, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{DrawState, Framebuffer, Gl, Texture, TextureDesc};
use crate::scene::declared::{
    switch_from_toml, switch_from_word, switch_word, PassSettings, Setting, Switch, Value,
    PASS_SETTINGS,
};
use crate::scene::Camera;
use glam::Vec3;
use linkme::distributed_slice;

/// Its `[render]` setting: the scene file's `ssao = …`, the flags `--ssao`, `--ssao=…` and
/// `--no-ssao`, the viewer panel's switch and Python's `set_render(ssao=…)`.
#[distributed_slice(PASS_SETTINGS)]
static SSAO_SETTING: Setting = Setting::switch::<SsaoSettings>(
    "ssao",
    "screen-space ambient occlusion, with its radius, samples, intensity and bias",
);

/// Screen-space ambient occlusion's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SsaoSettings {
    /// Whether the pass runs (off by default: the paper's frame stays the paper's).
    pub enabled: bool,
    /// Radius of the sampled hemisphere, world units.
    pub radius: f32,
    /// Samples per pixel, 1..=64.
    pub samples: u32,
    /// Exponent: ao = (1 − occluded fraction)^intensity.
    pub intensity: f32,
    /// How far in front of a sample a surface must be to occlude it, world units.
    pub bias: f32,
}

impl Default for SsaoSettings {
    fn default() -> Self {
        SsaoSettings {
            enabled: false,
            radius: 0.5,
            samples: 16,
            intensity: 1.0,
            bias: 0.025,
        }
    }
}

impl PassSettings for SsaoSettings {
    const KEY: &'static str = "ssao";
    fn validate(&self) -> std::result::Result<(), String> {
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return Err(format!("ssao radius {}: give a number > 0", self.radius));
        }
        if !(1..=64).contains(&self.samples) {
            return Err(format!("ssao samples {}: give 1..=64", self.samples));
        }
        if !(self.intensity >= 0.0 && self.intensity.is_finite()) {
            return Err(format!(
                "ssao intensity {}: give a number ≥ 0",
                self.intensity
            ));
        }
        if !(self.bias >= 0.0 && self.bias.is_finite()) {
            return Err(format!("ssao bias {}: give a number ≥ 0", self.bias));
        }
        Ok(())
    }
}

impl Switch for SsaoSettings {
    const PARTS: &'static [&'static str] = &["radius", "samples", "intensity", "bias"];
    fn on(&self) -> bool {
        self.enabled
    }
    fn turn(&mut self, on: bool) {
        self.enabled = on;
    }
    fn set_part(&mut self, key: &str, v: &toml::Value) -> std::result::Result<(), String> {
        match key {
            "radius" => self.radius = f32::from_toml(v)?,
            "samples" => self.samples = u32::from_toml(v)?,
            "intensity" => self.intensity = f32::from_toml(v)?,
            _ => self.bias = f32::from_toml(v)?,
        }
        Ok(())
    }
    fn part(&self, key: &str) -> String {
        match key {
            "radius" => self.radius.to_string(),
            "samples" => self.samples.to_string(),
            "intensity" => self.intensity.to_string(),
            _ => self.bias.to_string(),
        }
    }
    fn check(&self) -> std::result::Result<(), String> {
        self.validate()
    }
}

impl Value for SsaoSettings {
    const FORM: &'static str = "true, false, or { radius, samples, intensity, bias } (radius=0.5,samples=16 on the command line)";
    const SWITCH: bool = true;
    fn from_word(word: &str) -> std::result::Result<Self, String> {
        switch_from_word(word)
    }
    fn from_toml(v: &toml::Value) -> std::result::Result<Self, String> {
        switch_from_toml(v, Self::FORM)
    }
    fn word(&self) -> String {
        switch_word(self)
    }
}

/// The pass's targets: (ao, view depth) at half resolution, twice (the blur ping-pongs; the
/// result ends in `raw`).
struct Targets {
    raw: Texture,
    raw_fb: Framebuffer,
    blurred: Texture,
    blurred_fb: Framebuffer,
    generation: u64,
}

/// The SSAO pass: its targets, and whether it ran this frame.
pub struct SsaoPass {
    gl: Gl,
    targets: Option<Targets>,
    kernel: Vec<Vec3>,
    ran: bool,
}

impl Pass for SsaoPass {
    const INFO: PassInfo = PassInfo {
        name: "ssao",
        about: "screen-space ambient occlusion from the G-buffer, at half resolution, blurred",
        timed: true,
        programs: &[&OCCLUSION, &BLUR],
        views: &[ViewDesc {
            name: "ao",
            about: "screen-space ambient occlusion, 1 = open (white), 0 = closed",
            show: Show::Grey("ao"),
        }],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(SsaoPass {
            gl: gl.clone(),
            targets: None,
            kernel: Vec::new(),
            ran: false,
        })
    }

    fn output(&self, name: &str) -> Option<&Texture> {
        match (name, &self.targets) {
            ("ao", Some(t)) if self.ran => Some(&t.raw),
            _ => None,
        }
    }
}

/// `MAX_SAMPLES` in ssao.frag.
pub const MAX_SAMPLES: usize = 64;

/// The sample kernel: `n` points in the unit hemisphere around +Z, from a fixed seed (the same
/// every run), at least 0.15 above the tangent plane (samples along the surface itself would
/// only measure its curvature), and scaled so that they crowd towards the centre, where
/// occluders matter most: length ∝ lerp(0.1, 1, (i/n)²) (LearnOpenGL's distribution).
pub fn kernel(n: usize) -> Vec<Vec3> {
    let mut state: u32 = 0x9e37_79b9;
    let mut next = move || {
        // xorshift32: deterministic, no dependency.
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state as f32 / u32::MAX as f32
    };
    (0..n)
        .map(|i| {
            let dir = loop {
                let v = Vec3::new(next() * 2.0 - 1.0, next() * 2.0 - 1.0, next());
                let len = v.length();
                if len > 1e-3 && len <= 1.0 && v.z / len >= 0.15 {
                    break v / len;
                }
            };
            let t = i as f32 / n as f32;
            dir * next().max(0.1) * (0.1 + 0.9 * t * t)
        })
        .collect()
}

impl SsaoPass {
    /// The occlusion of this frame at half resolution, (ao, view depth), if the pass ran (for
    /// the ambient pass).
    pub fn result(&self) -> Option<&Texture> {
        self.output("ao")
    }

    fn targets(&mut self, g: &GBuffer) -> Result<()> {
        if self
            .targets
            .as_ref()
            .is_some_and(|t| t.generation == g.generation)
        {
            return Ok(());
        }
        let (w, h) = (g.layer_a.width(), g.layer_a.height());
        let half = |gl: &Gl| -> Result<(Texture, Framebuffer)> {
            let (hw, hh) = (w.div_ceil(2), h.div_ceil(2));
            let mut desc = TextureDesc::target(glow::RG16F, glow::RG, glow::FLOAT, hw, hh);
            desc.filter = glow::LINEAR; // the upsampling's bilinear fetch
            let tex = Texture::new(gl, desc, None)?;
            let fb = Framebuffer::new(gl, &[&tex], None)?;
            Ok((tex, fb))
        };
        let (raw, raw_fb) = half(&self.gl)?;
        let (blurred, blurred_fb) = half(&self.gl)?;
        self.targets = Some(Targets {
            raw,
            raw_fb,
            blurred,
            blurred_fb,
            generation: g.generation,
        });
        Ok(())
    }

    /// Computes this frame's occlusion, if `settings` turn SSAO on: occlusion and blur at half
    /// resolution (the ambient pass upsamples it where it uses it); the background is 1.
    /// No stage has a depth attachment: they sample the depth buffer (a feedback loop else).
    pub fn draw(
        &mut self,
        programs: &Programs,
        objects: &ObjectDraws,
        settings: &SsaoSettings,
        camera: &Camera,
    ) -> Result<()> {
        self.ran = false;
        if !settings.enabled {
            return Ok(());
        }
        let (g, quad) = (objects.gbuffer, objects.quad);
        let gl = self.gl.clone();
        self.targets(g)?;
        let n = (settings.samples as usize).clamp(1, MAX_SAMPLES);
        if self.kernel.len() != n {
            // Made for its size: the lengths grow over the whole kernel.
            self.kernel = kernel(n);
        }
        let kernel = &self.kernel;
        let t = self.targets.as_ref().expect("made above");
        let viewport = glam::Vec2::new(g.layer_a.width() as f32, g.layer_a.height() as f32);
        let stage = |key: ProgramKey, fb: &Framebuffer, input: Option<&Texture>| {
            fb.bind();
            let p = programs.get(key)?;
            p.bind();
            g.bind(&p);
            if let Some(input) = input {
                p.texture("u_half", input);
            }
            p.set_f32("u_radius", settings.radius);
            p.set_vec2("u_viewport", viewport);
            p.set_mat4("u_view", &camera.view());
            p.texture("u_depth", &g.depth_stencil);
            p.set_vec2("u_near_far", glam::Vec2::new(camera.near, camera.far));
            DrawState::default().apply(&gl);
            Ok::<_, crate::error::Error>(p)
        };

        let timing = log::log_enabled!(log::Level::Trace);
        let mut clock = std::time::Instant::now();
        let mut lap = |what: &str| {
            if timing {
                crate::gl::finish(&gl);
                log::trace!("ssao {what}: {:.2} ms", clock.elapsed().as_secs_f64() * 1e3);
                clock = std::time::Instant::now();
            }
        };
        let p = stage(OCCLUSION.plain(), &t.raw_fb, None)?;
        p.set_i32("u_samples", kernel.len() as i32);
        p.set_vec3_array("u_kernel", kernel);
        p.set_f32("u_bias", settings.bias);
        p.set_f32("u_intensity", settings.intensity);
        let aspect = viewport.x / viewport.y;
        let proj = camera.projection(aspect);
        p.set_vec2("u_proj", glam::Vec2::new(proj.x_axis.x, proj.y_axis.y));
        quad.draw();
        lap("occlusion");
        // The separable blur: raw → blurred across, blurred → raw down.
        let p = stage(BLUR.plain(), &t.blurred_fb, Some(&t.raw))?;
        p.set_ivec2("u_step", [1, 0]);
        quad.draw();
        lap("blur across");
        let p = stage(BLUR.plain(), &t.raw_fb, Some(&t.blurred))?;
        p.set_ivec2("u_step", [0, 1]);
        quad.draw();
        lap("blur down");
        self.ran = true;
        crate::gl::check_error(&gl, "drawing the SSAO pass")
    }
}

/// Stage 0 of ssao.frag: the occlusion, at half resolution.
static OCCLUSION: Shader = Shader::fullscreen("ssao", "ssao.frag").fixed(&["STAGE 0"]);
/// Stage 1: the separable blur, one direction per draw.
static BLUR: Shader = Shader::fullscreen("ssao_blur", "ssao.frag").fixed(&["STAGE 1"]);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn its_ranges_are_checked_and_name_the_setting() {
        let mut s = crate::scene::RenderSettings::default();
        assert!(s.validate().is_ok());
        s.pass_mut::<SsaoSettings>().samples = 65;
        assert!(s.validate().unwrap_err().to_string().contains("ssao"));
        let bad = SsaoSettings::from_word("radius=0.5,sample=3").unwrap_err();
        assert!(bad.contains("radius, samples, intensity and bias"), "{bad}");
        let on = SsaoSettings::from_word("radius=0.25,samples=8").unwrap();
        assert_eq!((on.enabled, on.radius, on.samples), (true, 0.25, 8));
        assert_eq!(SsaoSettings::from_word(&on.word()).unwrap(), on);
    }

    #[test]
    fn the_kernel_is_fixed_inside_the_hemisphere_and_crowds_the_centre() {
        let k = kernel(MAX_SAMPLES);
        assert_eq!(k, kernel(MAX_SAMPLES), "deterministic");
        for v in &k {
            assert!(v.length() <= 1.0 + 1e-6 && v.z > 0.0, "{v}");
            assert!(v.z / v.length() >= 0.15 - 1e-6, "{v}");
        }
        let first: f32 = k[..16].iter().map(|v| v.length()).sum::<f32>() / 16.0;
        let last: f32 = k[48..].iter().map(|v| v.length()).sum::<f32>() / 16.0;
        assert!(first < last, "{first} {last}");
    }
}
