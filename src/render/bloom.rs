//! Bloom, beyond the paper: the glow of bright light in a lens, physically based — in HDR
//! before the tone map, energy-conserving, a downsample / upsample chain (Jimenez 2014, "Next
//! generation post processing in Call of Duty: Advanced Warfare"). The first post pass:
//! `img = bloom.draw(&post, luminance)` gives the luminance mixed with its glow, or the
//! luminance itself when bloom is off (`[render] bloom`, `--bloom`; off in the paper's frame).
//!
//! The chain: level 0 is half the frame, each next level half the last, down to a smaller
//! side of [`MIN_SIDE`] or [`MAX_LEVELS`] levels (13-tap filter, `bloom.frag` stage 0); back up,
//! each level keeps `1 − radius` of itself and `radius` of the tent-filtered level below
//! (stage 1); the frame is then `(1 − intensity) · frame + intensity · glow` (stage 2). Every
//! filter's weights sum to 1, so the glow holds the frame's light, spread out: bloom moves
//! light, it adds none (`tests/bloom.rs`).

use super::shared::Post;
use super::{Define, Pass, PassInfo, Shader, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{DrawState, Framebuffer, Gl, Sampler, Texture, TextureDesc};
use crate::scene::declared::PASS_SETTINGS;
use crate::scene::declared::{
    switch_from_toml, switch_from_word, switch_word, PassSettings, Setting, Switch, Value,
};
use crate::scene::RenderSettings;
use glam::Vec2;
use linkme::distributed_slice;

/// Its `[render]` setting: the scene file's `bloom = …`, the flags `--bloom`, `--bloom=…` and
/// `--no-bloom`, the viewer panel's switch and Python's `set_render(bloom=…)`.
#[distributed_slice(PASS_SETTINGS)]
static BLOOM_SETTING: Setting = Setting::switch::<BloomSettings>(
    "bloom",
    "bloom: the frame mixed with its glow, in HDR before the tone map, its light kept",
);

/// Bloom (the `bloom` pass, beyond the paper): the frame mixed with its own glow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BloomSettings {
    /// Whether the pass runs (off by default: the paper's frame stays the paper's).
    pub enabled: bool,
    /// The glow's share of the frame, 0..=1: `(1 − intensity) · frame + intensity · glow`.
    pub intensity: f32,
    /// How far the glow reaches, in (0, 1): the share each level of the chain takes from the
    /// wider level below it.
    pub radius: f32,
}

impl Default for BloomSettings {
    fn default() -> Self {
        BloomSettings {
            enabled: false,
            intensity: 0.04,
            radius: 0.75,
        }
    }
}

impl PassSettings for BloomSettings {
    const KEY: &'static str = "bloom";
    fn validate(&self) -> Result<(), String> {
        if !(0.0..=1.0).contains(&self.intensity) {
            return Err(format!("bloom intensity {}: give 0..=1", self.intensity));
        }
        if !(self.radius > 0.0 && self.radius < 1.0) {
            return Err(format!(
                "bloom radius {}: give a number in (0, 1)",
                self.radius
            ));
        }
        Ok(())
    }
}

impl Switch for BloomSettings {
    const PARTS: &'static [&'static str] = &["intensity", "radius"];
    fn on(&self) -> bool {
        self.enabled
    }
    fn turn(&mut self, on: bool) {
        self.enabled = on;
    }
    fn set_part(&mut self, key: &str, v: &toml::Value) -> std::result::Result<(), String> {
        let v = f32::from_toml(v)?;
        match key {
            "intensity" => self.intensity = v,
            _ => self.radius = v,
        }
        Ok(())
    }
    fn part(&self, key: &str) -> String {
        match key {
            "intensity" => self.intensity,
            _ => self.radius,
        }
        .to_string()
    }
    fn check(&self) -> std::result::Result<(), String> {
        self.validate()
    }
}

impl Value for BloomSettings {
    const FORM: &'static str =
        "true, false, or { intensity, radius } (intensity=0.1,radius=0.8 on the command line)";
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

/// The chain stops at a level whose smaller side is at most this many texels.
pub const MIN_SIDE: u32 = 8;
/// At most this many levels.
pub const MAX_LEVELS: usize = 6;

/// One level: its downsampled image and, but for the last, its upsampled one.
struct Level {
    down: Target,
    up: Option<Target>,
}

/// An RGBA32F target (the frame's radiance can exceed half floats' 65504: a sun's highlight).
struct Target {
    texture: Texture,
    framebuffer: Framebuffer,
}

impl Target {
    fn new(gl: &Gl, (w, h): (u32, u32)) -> Result<Self> {
        let mut desc = TextureDesc::target(glow::RGBA32F, glow::RGBA, glow::FLOAT, w, h);
        desc.filter = glow::LINEAR;
        let texture = Texture::new(gl, desc, None)?;
        let framebuffer = Framebuffer::new(gl, &[&texture], None)?;
        Ok(Target {
            texture,
            framebuffer,
        })
    }

    fn size(&self) -> Vec2 {
        Vec2::new(self.texture.width() as f32, self.texture.height() as f32)
    }
}

/// The bloom pass: its chain and its output, made at the frame's size.
pub struct BloomPass {
    gl: Gl,
    levels: Vec<Level>,
    out: Option<Target>,
    /// Reads the frame's luminance (a nearest-filtered target) bilinearly.
    linear: Sampler,
    ran: bool,
}

/// `bloom.frag`, its three stages.
static BLOOM: Shader = Shader::fullscreen("bloom", "bloom.frag").varying(&[Define {
    name: "STAGE",
    values: &[0, 1, 2],
}]);

impl Pass for BloomPass {
    const INFO: PassInfo = PassInfo {
        name: "bloom",
        about: "bright light's glow, in HDR before the tone map: a down / up chain, mixed in",
        // Drawn by `Renderer::tonemap`, after the timed frame: its time is in "tonemap".
        timed: false,
        programs: &[&BLOOM],
        views: &[ViewDesc {
            name: "bloom",
            about: "the glow alone (the chain's top level), the paper's tone map, gamma 2.2",
            show: Show::Color("bloom"),
        }],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(BloomPass {
            gl: gl.clone(),
            levels: Vec::new(),
            out: None,
            linear: Sampler::linear_clamped(gl)?,
            ran: false,
        })
    }

    fn output(&self, name: &str) -> Option<&Texture> {
        let top = self
            .levels
            .first()
            .filter(|_| self.ran && name == "bloom")?;
        Some(&top.up.as_ref().unwrap_or(&top.down).texture)
    }

    fn reads_luminance(settings: &RenderSettings) -> bool {
        settings.pass::<BloomSettings>().enabled
    }
}

/// The chain's level sizes for a frame of `w` x `h`.
pub fn level_sizes(w: u32, h: u32) -> Vec<(u32, u32)> {
    let mut sizes = Vec::new();
    let (mut w, mut h) = (w, h);
    while sizes.len() < MAX_LEVELS && w.min(h) > MIN_SIDE {
        (w, h) = ((w / 2).max(1), (h / 2).max(1));
        sizes.push((w, h));
    }
    sizes
}

impl BloomPass {
    /// Makes the chain for a frame of `w` x `h`, if it is not that size already.
    fn fit(&mut self, w: u32, h: u32) -> Result<()> {
        let same = self
            .out
            .as_ref()
            .is_some_and(|o| (o.texture.width(), o.texture.height()) == (w, h));
        if same {
            return Ok(());
        }
        let sizes = level_sizes(w, h);
        let mut levels = Vec::with_capacity(sizes.len());
        for (i, &size) in sizes.iter().enumerate() {
            let last = i + 1 == sizes.len();
            levels.push(Level {
                down: Target::new(&self.gl, size)?,
                up: if last {
                    None
                } else {
                    Some(Target::new(&self.gl, size)?)
                },
            });
        }
        self.levels = levels;
        self.out = Some(Target::new(&self.gl, (w, h))?);
        Ok(())
    }

    /// With bloom on, `frame` (the luminance buffer) mixed with its glow, into this pass's
    /// target of the same size; else `frame` itself.
    pub fn draw<'a>(&'a mut self, post: &Post, frame: &'a Texture) -> Result<&'a Texture> {
        let b = post.settings.pass::<BloomSettings>();
        self.ran = false;
        if !b.enabled || level_sizes(frame.width(), frame.height()).is_empty() {
            return Ok(frame);
        }
        self.fit(frame.width(), frame.height())?;
        DrawState::default().apply(&self.gl);
        let quad = post.quad;
        // Down, from the frame.
        let p = post.programs.get(BLOOM.variant(&[0]))?;
        p.bind();
        let mut source = (
            frame,
            Vec2::new(frame.width() as f32, frame.height() as f32),
        );
        for level in &self.levels {
            level.down.framebuffer.bind();
            p.texture_with("u_source", source.0, Some(&self.linear));
            p.set_vec2("u_texel", source.1.recip());
            p.set_vec2("u_size", level.down.size());
            quad.draw();
            source = (&level.down.texture, level.down.size());
        }
        // Up, from the last level.
        let p = post.programs.get(BLOOM.variant(&[1]))?;
        p.bind();
        p.set_f32("u_radius", b.radius);
        for i in (0..self.levels.len() - 1).rev() {
            let below = &self.levels[i + 1];
            let below = below.up.as_ref().unwrap_or(&below.down);
            let level = &self.levels[i];
            let up = level.up.as_ref().expect("every level but the last has one");
            up.framebuffer.bind();
            p.texture("u_level", &level.down.texture);
            p.texture("u_source", &below.texture);
            p.set_vec2("u_texel", below.size().recip());
            p.set_vec2("u_size", up.size());
            quad.draw();
        }
        // Mixed into the frame.
        let top = &self.levels[0];
        let glow = top.up.as_ref().unwrap_or(&top.down);
        let out = self.out.as_ref().expect("made by fit");
        let p = post.programs.get(BLOOM.variant(&[2]))?;
        p.bind();
        out.framebuffer.bind();
        p.texture("u_frame", frame);
        p.texture("u_source", &glow.texture);
        p.set_vec2("u_texel", glow.size().recip());
        p.set_vec2("u_size", out.size());
        p.set_f32("u_intensity", b.intensity);
        quad.draw();
        self.ran = true;
        Ok(&out.texture)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chain_halves_down_to_its_smallest_side() {
        assert_eq!(
            level_sizes(128, 128),
            vec![(64, 64), (32, 32), (16, 16), (8, 8)]
        );
        assert_eq!(level_sizes(1024, 512).len(), MAX_LEVELS);
        assert_eq!(level_sizes(1024, 512)[5], (16, 8));
        assert!(level_sizes(8, 100).is_empty());
    }
}
