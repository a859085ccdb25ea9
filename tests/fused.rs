//! The fused frame (ambient + environment + lights + tone map + gamma in one draw into the
//! 8-bit target) gives the bytes the separate passes give, within one step, in every
//! configuration it is used for; and it is used exactly when nothing else reads the luminance.

mod common;

use pbr_gl::render::ssao::SsaoSettings;
use pbr_gl::render::View;
use pbr_gl::scene::{Antialiasing, Gamma, LightingMode, ToneMapper};
use pbr_gl::{Renderer, Scene};

use common::small_default_scene as scene;

/// The image fused and not, and whether the first was fused.
fn both(r: &mut Renderer, s: &Scene) -> (image::RgbaImage, image::RgbaImage, bool) {
    let gpu = r.upload(s).unwrap();
    let view = View::of(s, 0.7);
    // The deferred fused frame (tests/forward.rs compares the forward one).
    r.set_forward(false);
    r.set_fused(true);
    let fused = r.render_image(&gpu, &view).unwrap();
    let was = r.last_frame_fused();
    r.set_fused(false);
    let separate = r.render_image(&gpu, &view).unwrap();
    assert!(!r.last_frame_fused());
    r.set_fused(true);
    r.set_forward(true);
    (fused, separate, was)
}

fn environment(name: &str) -> pbr_gl::scene::environment::Environment {
    pbr_gl::scene::environment_named(name).unwrap()
}

fn max_step(a: &image::RgbaImage, b: &image::RgbaImage) -> u8 {
    a.as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap()
}

#[test]
fn a_fused_frame_gives_the_separate_passes_bytes() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    type Change = fn(&mut Scene);
    let cases: &[(&str, u32, Change)] = &[
        ("one light, the paper's pass", 1, |_| {}),
        ("five lights, the loop", 5, |_| {}),
        ("twenty lights, one loop", 20, |_| {}),
        ("no light", 0, |_| {}),
        // Drawn without sampling their maps (MATERIAL 0) beside the others, each group with
        // its program (the last test compares MATERIAL 0 with white maps sampled).
        ("half the objects' maps constants, five lights", 5, |s| {
            common::constant_maps(s, |i| i % 2 == 0)
        }),
        ("constant maps, the room behind, no light", 0, |s| {
            common::constant_maps(s, |_| true);
            s.apply_look(pbr_gl::scene::Look::Viewer);
            s.render.aa = Antialiasing::Fxaa;
        }),
        ("ssao", 3, |s| {
            s.render.pass_mut::<SsaoSettings>().enabled = true
        }),
        ("aces, srgb", 2, |s| {
            s.render.tonemap = ToneMapper::Aces;
            s.render.gamma = Gamma::Srgb;
        }),
        ("pbr-neutral, fxaa", 2, |s| {
            s.render.tonemap = ToneMapper::PbrNeutral;
            s.render.aa = Antialiasing::Fxaa;
        }),
        ("agx, per-light mode", 3, |s| {
            s.render.tonemap = ToneMapper::Agx;
            s.render.lighting = LightingMode::PerLight;
        }),
        ("reinhard, material layer", 4, |s| {
            s.render.tonemap = ToneMapper::Reinhard;
            s.render.gbuffer = pbr_gl::scene::GBufferLayout::MaterialLayer;
        }),
        (
            "the room, blurred behind, no light (the viewer look)",
            0,
            |s| {
                s.apply_look(pbr_gl::scene::Look::Viewer);
                s.render.aa = Antialiasing::Fxaa;
            },
        ),
        ("the sky with its sun, its map behind, one light", 1, |s| {
            s.environment = Some(environment("sky"));
        }),
        (
            "the viewer look (the room) supersampled 2 x 2, no light",
            0,
            |s| {
                s.apply_look(pbr_gl::scene::Look::Viewer);
                s.render.aa = Antialiasing::Ssaa2;
            },
        ),
        ("supersampled 4 x 4, ssao, two lights", 2, |s| {
            s.render.aa = Antialiasing::Ssaa4;
            s.render.pass_mut::<SsaoSettings>().enabled = true;
        }),
        (
            "the studio, ambient kept and behind, ssao, three lights",
            3,
            |s| {
                let mut env = environment("studio");
                env.keep_ambient = true;
                env.background = pbr_gl::scene::environment::EnvBackground::Ambient;
                env.specular_occlusion = true;
                env.energy_compensation = true;
                s.environment = Some(env);
                s.render.pass_mut::<SsaoSettings>().enabled = true;
            },
        ),
    ];
    for (name, lights, change) in cases {
        let mut s = scene(*lights);
        change(&mut s);
        let (fused, separate, was) = both(r, &s);
        let fusable = *name != "agx, per-light mode" || *lights == 1;
        assert_eq!(was, fusable, "{name}: fused?");
        let step = max_step(&fused, &separate);
        assert!(
            step <= 1,
            "{name}: fused and separate differ by {step} steps"
        );
        assert!(
            fused.pixels().any(|p| p.0 != fused.get_pixel(0, 0).0),
            "{name}: not flat"
        );
    }
}

#[test]
fn frames_that_need_the_luminance_are_not_fused() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    type Change = fn(&mut Scene);
    let cases: &[(&str, Change)] = &[
        ("phong", |s| {
            s.render.shading = pbr_gl::scene::Shading::Phong
        }),
        ("33 lights: two loop passes", |s| {
            s.orbit.as_mut().unwrap().count = 33
        }),
    ];
    for (name, change) in cases {
        let mut s = scene(2);
        change(&mut s);
        let (fused, separate, was) = both(r, &s);
        assert!(!was, "{name}: fused");
        assert_eq!(fused, separate, "{name}");
    }
    // render() reads the luminance: never fused.
    let s = scene(2);
    let gpu = r.upload(&s).unwrap();
    let frame = r.render(&gpu, &View::of(&s, 0.0)).unwrap();
    assert!(!r.last_frame_fused());
    assert!(frame.luminance.pixels().any(|p| p.0[0] > 0.0));
}

/// Constant materials, drawn without sampling (`MATERIAL 0`), give the bytes of the same
/// values sampled from white image maps times the same factors (`MATERIAL 1`): in the forward
/// frame, the fused frame over the G-buffer and the separate passes.
#[test]
fn constants_drawn_without_sampling_match_white_maps_sampled() {
    use pbr_gl::scene::{ColorMap, ImageData, Pixels, ScalarMap};
    use std::sync::Arc;
    let white = |rgb: bool| ImageData {
        name: "white.png".into(),
        width: 2,
        height: 2,
        pixels: Arc::new(if rgb {
            Pixels::Rgb8(vec![255; 12])
        } else {
            Pixels::R8(vec![255; 4])
        }),
        sampling: Default::default(),
    };
    let mut hr = common::renderer();
    let r = hr.renderer();
    for (name, lights, fused) in [
        ("forward, one light", 1, true),
        ("fused, four lights", 4, true),
        ("separate passes, four lights", 4, false),
        ("the room, no light", 0, true),
    ] {
        let mut constant = scene(lights);
        if name.starts_with("the room") {
            constant.apply_look(pbr_gl::scene::Look::Viewer);
        }
        common::constant_maps(&mut constant, |_| true);
        let mut sampled = constant.clone();
        for o in &mut sampled.objects {
            let m = &mut o.material;
            let f = &mut m.factors;
            let (ColorMap::Constant(c), ScalarMap::Constant(metal), ScalarMap::Constant(rough)) =
                (&m.albedo, &m.metalness, &m.roughness)
            else {
                unreachable!("constant_maps made them constants")
            };
            f.albedo = std::array::from_fn(|k| f.albedo[k] * c[k]);
            f.metalness *= metal;
            f.roughness *= rough;
            m.albedo = ColorMap::Image(white(true));
            m.metalness = ScalarMap::Image(white(false));
            m.roughness = ScalarMap::Image(white(false));
            assert!(m.samples_maps());
        }
        r.set_fused(fused);
        let mut images = [&constant, &sampled].map(|s| {
            let gpu = r.upload(s).unwrap();
            r.render_image(&gpu, &View::of(s, 0.7)).unwrap()
        });
        r.set_fused(true);
        let step = max_step(&images[0], &images[1]);
        assert!(step <= 1, "{name}: {step} steps");
        let [a, _] = &mut images;
        assert!(
            a.pixels().any(|p| p.0 != a.get_pixel(0, 0).0),
            "{name}: flat"
        );
    }
}
