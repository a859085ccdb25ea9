//! The forward frame (the fused frame's one draw made from each object's own triangles, no
//! G-buffer) gives the bytes the deferred frame gives — exactly where the mip level of a map
//! cannot differ, within a few steps on a few pixels where it can (the deferred passes take
//! the uv's change per pixel from the G-buffer's neighbours, the forward draw from the
//! fragment's own derivatives) — and it is used exactly when it may be.

mod common;

use pbr_gl::render::ssao::SsaoSettings;
use pbr_gl::render::View;
use pbr_gl::scene::{Gamma, LightingMode, ToneMapper};
use pbr_gl::{Renderer, Scene};

use common::compare;
use common::small_default_scene as scene;

/// The image forward and deferred (both fused when they can be), and whether the first was
/// drawn forward.
fn both(r: &mut Renderer, s: &Scene) -> (image::RgbaImage, image::RgbaImage, bool) {
    let gpu = r.upload(s).unwrap();
    let view = View::of(s, 0.7);
    r.set_forward(true);
    let forward = r.render_image(&gpu, &view).unwrap();
    let was = r.last_frame_forward();
    r.set_forward(false);
    let deferred = r.render_image(&gpu, &view).unwrap();
    assert!(!r.last_frame_forward());
    r.set_forward(true);
    (forward, deferred, was)
}

/// Every object's maps made constants (their mean look does not matter here): no mip level.
fn constants(s: &mut Scene) {
    common::constant_maps(s, |_| true);
}

#[test]
fn a_forward_frame_gives_the_deferred_frames_bytes() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    type Change = fn(&mut Scene);
    let cases: &[(&str, u32, Change)] = &[
        ("constant maps, one light", 1, constants),
        ("constant maps, a spot light", 1, |s| {
            constants(s);
            s.orbit = None;
            let at = glam::Vec3::new(2.0, 4.0, 3.0);
            s.lights = vec![pbr_gl::scene::Light::spot(
                at,
                -at,
                20.0,
                35.0,
                glam::Vec3::ONE,
                40.0,
            )];
        }),
        ("one light", 1, |_| {}),
        (
            "constant maps, two lights (the loop's program)",
            2,
            constants,
        ),
        ("two lights", 2, |_| {}),
        ("no light", 0, |_| {}),
        ("aces, srgb", 1, |s| {
            s.render.tonemap = ToneMapper::Aces;
            s.render.gamma = Gamma::Srgb;
        }),
        ("an alpha-tested object", 1, |s| {
            // Holes where its roughness map is below one half: cut in every pass.
            let m = &mut s.objects[1].material;
            m.alpha = Some(pbr_gl::scene::AlphaMask {
                coverage: m.roughness.clone(),
                cutoff: 0.5,
            });
        }),
        ("agx, material layer", 1, |s| {
            s.render.tonemap = ToneMapper::Agx;
            s.render.gbuffer = pbr_gl::scene::GBufferLayout::MaterialLayer;
        }),
        (
            "constant maps, the room blurred behind, no light (the viewer look)",
            0,
            |s| {
                constants(s);
                s.apply_look(pbr_gl::scene::Look::Viewer);
                s.render.aa = pbr_gl::scene::Antialiasing::Fxaa;
            },
        ),
        ("constant maps, the sky with its sun, one light", 1, |s| {
            constants(s);
            s.environment = Some(pbr_gl::scene::environment_named("sky").unwrap());
        }),
        (
            "constant maps, the viewer look supersampled 2 x 2",
            0,
            |s| {
                constants(s);
                s.apply_look(pbr_gl::scene::Look::Viewer);
                s.render.aa = pbr_gl::scene::Antialiasing::Ssaa2;
            },
        ),
        (
            "half the objects' maps constants (MATERIAL 0 beside 1)",
            1,
            |s| {
                common::constant_maps(s, |i| i % 2 == 0);
            },
        ),
        (
            "scalar maps constants beside images (SCALAR_MAPS 0 to 3)",
            1,
            |s| {
                use pbr_gl::scene::ScalarMap;
                // The albedo and normal maps kept; the even objects with constant metalness
                // and roughness, the first two with a constant occlusion, the others with a
                // roughness image as their occlusion map: four groups, every value.
                let image = s
                    .objects
                    .iter()
                    .map(|o| o.material.roughness.clone())
                    .find(|m| matches!(m, ScalarMap::Image(_)))
                    .expect("a roughness image");
                for (i, o) in s.objects.iter_mut().enumerate() {
                    let m = &mut o.material;
                    if i % 2 == 0 {
                        m.metalness = ScalarMap::Constant(0.8);
                        m.roughness = ScalarMap::Constant(0.35);
                    }
                    m.occlusion = match i {
                        0 | 1 => ScalarMap::Constant(0.9),
                        _ => image.clone(),
                    };
                }
                let bits: std::collections::BTreeSet<u8> =
                    s.objects.iter().map(|o| o.material.scalar_maps()).collect();
                assert_eq!(bits.len(), 4, "{bits:?}");
            },
        ),
        ("the studio, ambient kept and behind", 1, |s| {
            let mut env = pbr_gl::scene::environment_named("studio").unwrap();
            env.keep_ambient = true;
            env.background = pbr_gl::scene::environment::EnvBackground::Ambient;
            s.environment = Some(env);
        }),
    ];
    for (name, lights, change) in cases {
        let mut s = scene(*lights);
        change(&mut s);
        let (forward, deferred, was) = both(r, &s);
        assert!(was, "{name}: forward?");
        let (step, share) = compare(&forward, &deferred);
        eprintln!(
            "{name}: {step} steps at most, {:.3}% of channels by more than 1",
            share * 100.0
        );
        if name.starts_with("constant") || name.contains("material layer") {
            // No mip level to choose (or chosen in the G-buffer pass from the same
            // derivatives): float rounding only.
            assert!(step <= 1, "{name}: {step} steps");
        } else {
            // Where the two ways of taking the uv's change per pixel pick another mip level.
            assert!(step <= 16 && share < 0.01, "{name}: {step} steps, {share}");
        }
        assert!(
            forward.pixels().any(|p| p.0 != forward.get_pixel(0, 0).0),
            "{name}: not flat"
        );
    }
}

#[test]
fn only_fused_frames_of_few_lights_in_the_auto_mode_without_ssao_are_drawn_forward() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    type Change = fn(&mut Scene);
    let cases: &[(&str, u32, Change)] = &[
        ("three lights", 3, |_| {}),
        ("ssao", 1, |s| {
            s.render.pass_mut::<SsaoSettings>().enabled = true
        }),
        ("per-light mode", 1, |s| {
            s.render.lighting = LightingMode::PerLight
        }),
        ("single-pass mode", 2, |s| {
            s.render.lighting = LightingMode::SinglePass
        }),
        ("not fused: phong shading", 1, |s| {
            s.render.shading = pbr_gl::scene::Shading::Phong
        }),
    ];
    for (name, lights, change) in cases {
        let mut s = scene(*lights);
        change(&mut s);
        let (forward, deferred, was) = both(r, &s);
        assert!(!was, "{name}: forward");
        assert_eq!(forward, deferred, "{name}");
    }
    // Off, a one-light frame is the deferred fused frame.
    let s = scene(1);
    let gpu = r.upload(&s).unwrap();
    r.set_forward(false);
    r.render_image(&gpu, &View::of(&s, 0.0)).unwrap();
    assert!(r.last_frame_fused() && !r.last_frame_forward());
    r.set_forward(true);
    r.render_image(&gpu, &View::of(&s, 0.0)).unwrap();
    assert!(r.last_frame_fused() && r.last_frame_forward());
}
