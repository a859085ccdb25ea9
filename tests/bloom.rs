//! Bloom (`render/bloom.rs`): it moves light and adds none, it spreads a point evenly, and off
//! it leaves the frame as it was. Checked on read-backs with sums and symmetries computed on
//! the CPU.

mod common;

use pbr_gl::gl::{FullscreenTriangle, Texture, TextureDesc};
use pbr_gl::render::bloom::{BloomPass, BloomSettings};
use pbr_gl::render::shared::Post;
use pbr_gl::render::{Pass, Programs, Shaders, View};
use pbr_gl::scene::{RenderSettings, Scene, ToneMapper};

/// An RGBA32F texture of `w` x `h` with `f(x, y)` in every channel but alpha (rows bottom-up).
fn texture(gl: &pbr_gl::gl::Gl, w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> Texture {
    let mut data = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            let v = f(x, y);
            data.extend([v, v, v, 1.0]);
        }
    }
    let desc = TextureDesc::target(glow::RGBA32F, glow::RGBA, glow::FLOAT, w, h);
    Texture::new(gl, desc, Some(bytemuck::cast_slice(&data))).unwrap()
}

fn bloom_on(intensity: f32) -> RenderSettings {
    let mut s = RenderSettings::default();
    *s.pass_mut::<BloomSettings>() = BloomSettings {
        enabled: true,
        intensity,
        ..BloomSettings::default()
    };
    s
}

#[test]
fn a_bright_point_spreads_symmetrically_and_keeps_its_light() {
    let mut h = common::renderer();
    let gl = h.renderer().gl().clone();
    let programs = Programs::lazy(&gl, &Shaders::builtin());
    let quad = FullscreenTriangle::new(&gl).unwrap();
    // A 2 x 2 block in the middle of a 128² black frame: its centre is a texel corner of every
    // level of the chain, so the glow must be symmetric about it, across and down.
    let n = 128;
    let frame = texture(&gl, n, n, |x, y| {
        if (63..=64).contains(&x) && (63..=64).contains(&y) {
            1000.0
        } else {
            0.0
        }
    });
    let settings = bloom_on(0.5);
    let post = Post {
        programs: &programs,
        quad: &quad,
        settings: &settings,
    };
    let mut bloom = BloomPass::new(&gl).unwrap();
    let out = bloom.draw(&post, &frame).unwrap().read_f32(glow::RGBA, 4);
    let glow = bloom.output("bloom").unwrap();
    let (gw, gh) = (glow.width() as usize, glow.height() as usize);
    let g: Vec<f32> = glow.read_f32(glow::RED, 1);
    let at = |x: usize, y: usize| g[y * gw + x];
    let peak = g.iter().cloned().fold(0.0, f32::max);
    assert!(peak > 0.0);
    let mut worst = 0f32;
    for y in 0..gh {
        for x in 0..gw {
            let v = at(x, y);
            for mirrored in [at(gw - 1 - x, y), at(x, gh - 1 - y), at(y, x)] {
                worst = worst.max((v - mirrored).abs());
            }
        }
    }
    assert!(worst <= 1e-4 * peak, "asymmetry {worst} of a peak {peak}");
    // Spread, not added: the glow holds the block's light (its mean times its area), and the
    // frame is (1 − i) · frame + i · glow, whose sum is the frame's.
    let light = 4.0 * 1000.0;
    let glow_light = g.iter().sum::<f32>() * (n * n) as f32 / (gw * gh) as f32;
    assert!(
        (glow_light - light).abs() < 1e-3 * light,
        "{glow_light} vs {light}"
    );
    let out_light: f32 = out.chunks(4).map(|p| p[0]).sum();
    assert!((out_light - light).abs() < 1e-3 * light, "{out_light}");
    // And it reaches: a quarter of the light leaves the block's own pixels.
    let kept: f32 = [(63, 63), (64, 63), (63, 64), (64, 64)]
        .iter()
        .map(|&(x, y)| out[(y * n as usize + x) * 4])
        .sum();
    assert!(kept < 0.75 * light, "{kept} of {light} stayed");
}

#[test]
fn bloom_off_returns_the_frame_itself() {
    let mut h = common::renderer();
    let gl = h.renderer().gl().clone();
    let programs = Programs::lazy(&gl, &Shaders::builtin());
    let quad = FullscreenTriangle::new(&gl).unwrap();
    let frame = texture(&gl, 64, 64, |x, _| x as f32);
    let settings = RenderSettings::default();
    assert!(!settings.pass::<BloomSettings>().enabled, "off by default");
    let post = Post {
        programs: &programs,
        quad: &quad,
        settings: &settings,
    };
    let mut bloom = BloomPass::new(&gl).unwrap();
    assert!(std::ptr::eq(bloom.draw(&post, &frame).unwrap(), &frame));
    assert!(bloom.output("bloom").is_none());
    assert_eq!(programs.compiled(), 0, "nothing drawn, nothing compiled");
}

#[test]
fn a_lit_frame_keeps_its_light_and_gains_no_more_than_its_intensity() {
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 128;
    scene.render.height = 128;
    // Linear, unclamped at this exposure, no gamma: a byte is the mixed radiance × exposure.
    scene.render.tonemap = ToneMapper::Linear;
    scene.render.gamma = pbr_gl::scene::Gamma::Power(1.0);
    let mut r = common::renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let plain = r.renderer().render(&gpu, &View::of(&scene, 0.0)).unwrap();
    let max = plain
        .luminance
        .pixels()
        .map(|p| p[0].max(p[1]).max(p[2]))
        .fold(0.0, f32::max);
    scene.render.exposure = 0.9 / max;
    *scene.render.pass_mut::<BloomSettings>() = bloom_on(0.3).pass();
    let view = View::of(&scene, 0.0);
    let lit = r.renderer().render(&gpu, &view).unwrap();
    let glow = r.renderer().read_output("bloom").expect("bloom ran");
    let mean = |v: &mut dyn Iterator<Item = f32>| {
        let (s, n) = v.fold((0.0f64, 0usize), |(s, n), x| (s + x as f64, n + 1));
        s / n as f64
    };
    let frame = mean(&mut lit.luminance.pixels().map(|p| p[0]));
    let glow = mean(&mut glow.pixels().map(|p| p[0]));
    // The glow is the frame's light spread: the same mean (the clamped edges aside).
    assert!(
        (glow - frame).abs() < 0.02 * frame,
        "glow {glow} vs frame {frame}"
    );
    let shown =
        mean(&mut lit.image.pixels().map(|p| p[0] as f32 / 255.0)) / scene.render.exposure as f64;
    let plain_shown = mean(
        &mut plain_image(&mut r, &gpu, &scene)
            .pixels()
            .map(|p| p[0] as f32 / 255.0),
    ) / scene.render.exposure as f64;
    // What bloom adds is at most its intensity times the frame's light, and here, light kept,
    // nearly nothing.
    assert!(
        shown - plain_shown <= 0.3 * frame + 0.01 * frame,
        "{shown} vs {plain_shown}"
    );
    assert!(
        (shown - plain_shown).abs() < 0.02 * frame,
        "{shown} vs {plain_shown}"
    );
}

fn plain_image(
    r: &mut pbr_gl::HeadlessRenderer,
    gpu: &pbr_gl::render::GpuScene,
    scene: &Scene,
) -> image::RgbaImage {
    let mut s = scene.clone();
    s.render.pass_mut::<BloomSettings>().enabled = false;
    r.renderer().render_image(gpu, &View::of(&s, 0.0)).unwrap()
}

/// A scene file of `[render]` lines (the paper's look), its error as text.
fn render_table(lines: &str) -> Result<RenderSettings, String> {
    let text = format!("[render]\nlook = \"paper\"\n{lines}");
    Scene::from_toml(&text, "s.toml", ".")
        .map(|s| s.render)
        .map_err(|e| e.to_string())
}

#[test]
fn its_setting_reads_the_same_from_a_file_and_a_word_and_names_its_mistakes() {
    use pbr_gl::scene::declared::{set, setting, Given};
    let file = render_table("bloom = { intensity = 0.1, radius = 0.8 }\n").unwrap();
    let want = BloomSettings {
        enabled: true,
        intensity: 0.1,
        radius: 0.8,
    };
    assert_eq!(file.pass::<BloomSettings>(), want);
    let mut word = RenderSettings::default();
    set(&mut word, "bloom", Given::Word("intensity=0.1,radius=0.8")).unwrap();
    assert_eq!(word.pass::<BloomSettings>(), want);
    let back = setting("bloom").unwrap().get(&word);
    let mut again = RenderSettings::default();
    set(&mut again, "bloom", Given::Word(&back)).unwrap();
    assert_eq!(again, word, "{back}");
    assert!(
        render_table("bloom = true\n")
            .unwrap()
            .pass::<BloomSettings>()
            .enabled
    );
    assert_eq!(
        render_table("bloom = false\n").unwrap(),
        render_table("").unwrap(),
        "off is the default"
    );
    for (lines, says) in [
        ("\nbloom = { intensity = 2 }\n", ":4:"),
        ("bloom = { intensity = 2 }\n", "give 0..=1"),
        ("bloom = { glow = 1 }\n", "use intensity and radius"),
        ("blom = true\n", "did you mean `bloom`"),
        ("bloom = [1]\n", "expected true, false"),
    ] {
        let e = render_table(lines).unwrap_err();
        assert!(e.contains(says), "{lines:?}: {e}");
    }
    // Set in code past its range, it is caught where every setting is.
    let mut s = RenderSettings::default();
    s.pass_mut::<BloomSettings>().radius = 1.0;
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("bloom") && e.contains("(0, 1)"), "{e}");
}

#[test]
fn a_frame_with_bloom_is_not_fused() {
    // The fused frame has no luminance buffer for bloom to read: on, the frame is drawn pass
    // by pass; off, the fused frame stands.
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 64;
    scene.render.height = 64;
    let mut r = common::renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    for on in [true, false] {
        scene.render.pass_mut::<BloomSettings>().enabled = on;
        r.renderer()
            .render_image(&gpu, &View::of(&scene, 0.0))
            .unwrap();
        assert_eq!(r.renderer().last_frame_fused(), !on, "bloom {on}");
    }
}
