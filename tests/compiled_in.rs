//! The lights compiled in (`Renderer::set_lights_compiled_in`): a fused or forward frame whose
//! lights are the last such frame's is drawn with them written into its program as
//! constants. It gives the image the loop over the uniform block gives, it is used exactly
//! from the second frame of the same lights, a change of lights is drawn as the new lights
//! (not the compiled ones), and only the last few such programs are kept.

mod common;

use glam::Vec3;
use pbr_gl::render::View;
use pbr_gl::scene::{Light, SpotRamp};
use pbr_gl::{Renderer, Scene};

use common::compare;
use common::small_default_scene as scene;

/// `s` drawn once with the loop, then twice with compiling in allowed: the loop's image, the
/// second of those (the lights compiled in), and whether they were.
fn loop_and_compiled(
    r: &mut Renderer,
    s: &Scene,
    t: f32,
) -> (image::RgbaImage, image::RgbaImage, bool) {
    let gpu = r.upload(s).unwrap();
    let view = View::of(s, t);
    r.set_lights_compiled_in(false);
    let looped = r.render_image(&gpu, &view).unwrap();
    assert!(!r.last_frame_lights_compiled_in());
    r.set_lights_compiled_in(true);
    let first = r.render_image(&gpu, &view).unwrap(); // the lights repeat: compiled in
    let again = r.render_image(&gpu, &view).unwrap();
    assert_eq!(first, again, "the same program twice");
    (looped, again, r.last_frame_lights_compiled_in())
}

fn spot(at: Vec3, ramp: SpotRamp, range: Option<f32>) -> Light {
    let mut l = Light::spot(at, -at, 20.0, 35.0, Vec3::new(1.0, 0.8, 0.6), 40.0);
    l.spot_ramp = ramp;
    l.range = range;
    l
}

#[test]
fn the_lights_compiled_in_give_the_loops_image() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    type Change = fn(&mut Scene);
    let cases: &[(&str, u32, Change)] = &[
        (
            "the paper's five lights (fused over the G-buffer)",
            5,
            |_| {},
        ),
        ("one light (forward)", 1, |_| {}),
        ("two lights (forward, the loop's program)", 2, |_| {}),
        ("twelve lights", 12, |_| {}),
        (
            "spot lights, glTF's ramp and a range, a directional light",
            0,
            |s| {
                s.lights = vec![
                    spot(Vec3::new(2.0, 4.0, 3.0), SpotRamp::Squared, Some(9.0)),
                    spot(Vec3::new(-3.0, 3.0, 2.0), SpotRamp::Smoothstep, None),
                    Light::directional(Vec3::new(-0.3, -1.0, -0.2), Vec3::ONE, 2.0),
                ];
            },
        ),
        ("a point light inside the scene (its cube map)", 0, |s| {
            s.orbit = None;
            s.lights = vec![Light::point(Vec3::new(0.3, 1.2, 0.4), Vec3::ONE, 6.0)];
        }),
        (
            "the viewer look: the room, MSAA 4x, no light (its constants)",
            0,
            |s| {
                s.apply_look(pbr_gl::scene::Look::Viewer);
            },
        ),
        ("the sky with its sun, turned, and a light; aces", 1, |s| {
            let mut sky = pbr_gl::scene::environment_named("sky").unwrap();
            sky.rotation_deg = 40.0;
            s.environment = Some(sky);
            s.render.tonemap = pbr_gl::scene::ToneMapper::Aces;
            s.render.exposure = 0.7;
        }),
        (
            "the studio, ambient kept, reinhard, gamma 2.2, twelve lights",
            12,
            |s| {
                let mut env = pbr_gl::scene::environment_named("studio").unwrap();
                env.keep_ambient = true;
                s.environment = Some(env);
                s.render.tonemap = pbr_gl::scene::ToneMapper::Reinhard;
                s.render.white_point = 3.0;
                s.render.gamma = pbr_gl::scene::Gamma::Power(2.2);
            },
        ),
    ];
    for (name, lights, change) in cases {
        let mut s = scene(*lights);
        change(&mut s);
        let (looped, compiled, was) = loop_and_compiled(r, &s, 0.7);
        let (step, share) = compare(&looped, &compiled);
        eprintln!(
            "{name}: {step} steps at most, {:.3}% of channels by more than 1",
            share * 100.0
        );
        assert!(was, "{name}: the lights were not compiled in");
        // The same code with constants for uniforms: float rounding at most, where the
        // compiler folds what it can.
        assert!(step <= 2 && share < 0.001, "{name}: {step} steps, {share}");
    }
}

#[test]
fn changed_lights_are_drawn_as_they_are_now() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    let s = scene(5);
    let gpu = r.upload(&s).unwrap();
    let (a, b) = (View::of(&s, 0.2), View::of(&s, 1.4));
    r.set_lights_compiled_in(false);
    let want = r.render_image(&gpu, &b).unwrap();
    r.set_lights_compiled_in(true);
    let before = r.programs_with_lights_in();
    let lit_a = r.render_image(&gpu, &a).unwrap();
    assert_eq!(
        r.programs_with_lights_in(),
        before,
        "a first frame: the loop"
    );
    assert_eq!(r.render_image(&gpu, &a).unwrap(), lit_a);
    assert_eq!(
        r.programs_with_lights_in(),
        before + 1,
        "a repeat: compiled in"
    );
    let got = r.render_image(&gpu, &b).unwrap();
    assert_eq!(got, want, "the new lights, through the loop");
    assert_ne!(got, lit_a);
}

#[test]
fn only_the_last_few_programs_with_lights_in_are_kept() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    let s = scene(3);
    let gpu = r.upload(&s).unwrap();
    let mut images = Vec::new();
    for i in 0..pbr_gl::render::WITH_DEFINE + 3 {
        let view = View::of(&s, 0.3 * i as f32);
        r.render_image(&gpu, &view).unwrap();
        images.push(r.render_image(&gpu, &view).unwrap());
        assert!(r.programs_with_lights_in() <= pbr_gl::render::WITH_DEFINE);
    }
    assert_eq!(r.programs_with_lights_in(), pbr_gl::render::WITH_DEFINE);
    // The first light set again: its program was let go, and is made again, the same.
    let view = View::of(&s, 0.0);
    r.render_image(&gpu, &view).unwrap();
    assert_eq!(r.render_image(&gpu, &view).unwrap(), images[0]);
}

#[test]
fn a_define_that_does_not_compile_is_an_error_and_is_not_kept() {
    use pbr_gl::render::{Programs, Shaders};
    let mut hr = common::renderer();
    let gl = hr.renderer().gl().clone();
    let programs = Programs::lazy(&gl, &Shaders::builtin());
    let key = *programs
        .declared()
        .iter()
        .find(|k| k.shader().name == "lighting_fused")
        .unwrap();
    let err = programs
        .get_with(key, "LIGHTS_COMPILED_IN (vec3(")
        .err()
        .expect("a syntax error");
    assert!(err.to_string().contains("lighting.frag"), "{err}");
    assert_eq!(programs.compiled_with_define(), 0);
    let none = |i: usize| format!("LIGHTS_COMPILED_IN vec3(0.{i})");
    let first = programs.get_with(key, &none(1)).unwrap();
    let again = programs.get_with(key, &none(1)).unwrap();
    assert!(
        std::rc::Rc::ptr_eq(&first, &again),
        "kept, not compiled again"
    );
    for i in 2..=pbr_gl::render::WITH_DEFINE + 2 {
        programs.get_with(key, &none(i)).unwrap();
    }
    assert_eq!(programs.compiled_with_define(), pbr_gl::render::WITH_DEFINE);
    let back = programs.get_with(key, &none(1)).unwrap();
    assert!(
        !std::rc::Rc::ptr_eq(&first, &back),
        "let go, compiled again"
    );
}

#[test]
fn a_changed_setting_is_drawn_as_it_is_now() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    let mut s = scene(0);
    s.apply_look(pbr_gl::scene::Look::Viewer);
    let gpu = r.upload(&s).unwrap();
    let view = View::of(&s, 0.5);
    r.render_image(&gpu, &view).unwrap();
    r.render_image(&gpu, &view).unwrap();
    assert!(r.last_frame_lights_compiled_in());
    let mut brighter = view.clone();
    brighter.settings.exposure *= 1.5;
    let got = r.render_image(&gpu, &brighter).unwrap();
    assert!(
        !r.last_frame_lights_compiled_in(),
        "a new exposure: the uniforms"
    );
    r.set_lights_compiled_in(false);
    r.render_image(&gpu, &view).unwrap();
    assert_eq!(got, r.render_image(&gpu, &brighter).unwrap());
}
