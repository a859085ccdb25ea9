//! Static shadows: a light whose shadow map would come out the same is not drawn again, and
//! every frame is byte-identical to one that draws every map — after the camera moves, an
//! object moves, a light moves, or a setting changes.

mod common;

use pbr_gl::render::View;
use pbr_gl::{GpuScene, HeadlessRenderer, Renderer, Scene};

fn scene(lights: u32) -> Scene {
    let mut s = Scene::default_scene().unwrap();
    s.render.width = 64;
    s.render.height = 64;
    if let Some(rig) = s.orbit.as_mut() {
        rig.count = lights;
    }
    s
}

/// The frame with every map drawn, by the same renderer with reuse off (a second renderer
/// would make its own context current on this thread); reuse is on again after it, with
/// every map to be drawn anew.
fn fresh(r: &mut Renderer, gpu: &GpuScene, view: &View) -> image::RgbaImage {
    r.set_shadow_reuse(false);
    let image = r.render_image(gpu, view).unwrap();
    r.set_shadow_reuse(true);
    image
}

fn check(hr: &mut HeadlessRenderer, lights: u32, mode: &str) {
    let r = hr.renderer();
    let mut s = scene(lights);
    s.render.lighting = mode.parse().unwrap();
    let mut gpu = r.upload(&s).unwrap();
    let view = View::of(&s, 0.0);
    let first = r.render_image(&gpu, &view).unwrap();
    let drawn = r.shadow_maps_drawn();
    // The camera moves: every map is reused.
    let mut moved = view.clone();
    moved.camera.theta_deg += 30.0;
    let second = r.render_image(&gpu, &moved).unwrap();
    if lights == 1 || mode == "single-pass" {
        assert_eq!(
            r.shadow_maps_drawn(),
            drawn,
            "{mode}, {lights} lights: the maps were drawn again for a new camera"
        );
    }
    assert_eq!(
        second,
        fresh(r, &gpu, &moved),
        "{mode}, {lights} lights: camera moved"
    );
    assert_eq!(
        first,
        fresh(r, &gpu, &view),
        "{mode}, {lights} lights: first frame"
    );
    // Warm again, then each change: an object moves (its shadows with it), the lights move,
    // the shadow settings change.
    r.render_image(&gpu, &view).unwrap();
    let mut edited = s.clone();
    edited.objects[2].transform.translate.x += 0.6;
    r.update(&mut gpu, &s, &edited).unwrap();
    let view = View::of(&edited, 0.0);
    let got = r.render_image(&gpu, &view).unwrap();
    assert_eq!(got, fresh(r, &gpu, &view), "{mode}: object moved");
    r.render_image(&gpu, &view).unwrap();
    let mut later = View::of(&edited, 1.5);
    let got = r.render_image(&gpu, &later).unwrap();
    assert_eq!(got, fresh(r, &gpu, &later), "{mode}: lights moved");
    r.render_image(&gpu, &later).unwrap();
    later.settings.shadow.cull = pbr_gl::scene::ShadowCull::Back;
    let got = r.render_image(&gpu, &later).unwrap();
    assert_eq!(got, fresh(r, &gpu, &later), "{mode}: cull changed");
}

#[test]
fn reused_shadow_maps_give_the_frame_every_map_drawn_gives() {
    let mut hr = common::renderer();
    for (lights, mode) in [(1, "per-light"), (5, "per-light"), (5, "single-pass")] {
        check(&mut hr, lights, mode);
    }
}

#[test]
fn the_same_frame_again_draws_no_shadow_map() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    let s = scene(5);
    let gpu = r.upload(&s).unwrap();
    let view = View::of(&s, 0.0);
    r.render_image(&gpu, &view).unwrap();
    let drawn = r.shadow_maps_drawn();
    assert!(drawn >= 5);
    r.render_image(&gpu, &view).unwrap();
    assert_eq!(
        r.shadow_maps_drawn(),
        drawn,
        "nothing changed: nothing drawn"
    );
    r.set_shadow_reuse(false);
    r.render_image(&gpu, &view).unwrap();
    assert_eq!(
        r.shadow_maps_drawn(),
        2 * drawn,
        "reuse off: every map drawn"
    );
}
