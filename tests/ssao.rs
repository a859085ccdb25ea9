//! Ambient occlusion: the SSAO pass (contact darkening where it belongs, none on flat ground,
//! no halo at the screen's edges or around the background, deterministic) and AO maps (they
//! scale the ambient term exactly, and never the direct lights).

mod common;

use glam::Vec3;
use pbr_gl::render::ssao::SsaoSettings;
use pbr_gl::render::Inspect;
use pbr_gl::scene::{GBufferLayout, MeshData, ScalarMap, Transform};
use pbr_gl::{Scene, View};

fn ssao_on() -> SsaoSettings {
    SsaoSettings {
        enabled: true,
        ..SsaoSettings::default()
    }
}

/// The SSAO buffer is at half resolution: its texel (i, j) (rows top-down) was computed
/// from the G-buffer pixel (2i, 2j + 1) of an even-sized frame.
fn source_pixel(i: u32, j: u32) -> (u32, u32) {
    (2 * i, 2 * j + 1)
}

/// Renders `scene` and returns (AO buffer at half resolution, G-buffer layer a at full
/// resolution), rows top-down.
fn ao_and_positions(
    scene: &Scene,
) -> (
    image::ImageBuffer<image::Luma<f32>, Vec<f32>>,
    image::Rgba32FImage,
) {
    let mut r = common::renderer();
    let gpu = r.renderer().upload(scene).unwrap();
    let frame = r.renderer().render(&gpu, &View::of(scene, 0.0)).unwrap();
    common::assert_finite("ssao scene", &frame.luminance);
    let ao = r
        .renderer()
        .read_output("ao")
        .expect("SSAO on: the pass made its buffer");
    let (a, _) = r.renderer().read_gbuffer();
    (ao, a)
}

fn floor_and_box() -> Scene {
    let mut scene = common::empty_scene(256);
    *scene.render.pass_mut::<SsaoSettings>() = ssao_on();
    scene.render.ambient = Vec3::splat(2.0); // SSAO darkens the ambient term only
    scene.objects = vec![
        common::constant_object(
            "floor",
            MeshData::plane(6.0, 6.0, 1.0),
            [0.8; 3],
            0.0,
            0.5,
            Transform::default(),
        ),
        common::constant_object(
            "box",
            MeshData::cuboid(Vec3::ONE),
            [0.8; 3],
            0.0,
            0.5,
            Transform {
                translate: Vec3::new(0.0, 0.5, 0.0),
                ..Transform::default()
            },
        ),
    ];
    scene.camera.target = Vec3::ZERO;
    scene.camera.theta_deg = 30.0;
    scene.camera.phi_deg = 50.0;
    scene.camera.distance = 5.0;
    scene
}

#[test]
fn the_floor_darkens_at_a_box_base_and_nowhere_else() {
    let scene = floor_and_box();
    let (ao, pos) = ao_and_positions(&scene);
    assert_eq!(ao.dimensions(), (128, 128));
    let (mut near, mut far) = (Vec::new(), Vec::new());
    for (i, j, v) in ao.enumerate_pixels() {
        let (x, y) = source_pixel(i, j);
        let p = pos.get_pixel(x, y);
        let (px, py, pz) = (p[0], p[1], p[2]);
        if py.abs() > 1e-3 || (p[3] == 0.0 && py == 0.0 && px == 0.0 && pz == 0.0) {
            continue; // not the floor (the box, or the background)
        }
        // Distance on the floor from the box's footprint [-0.5, 0.5]².
        let dx = (px.abs() - 0.5).max(0.0);
        let dz = (pz.abs() - 0.5).max(0.0);
        let d = (dx * dx + dz * dz).sqrt();
        let v = v[0];
        if d > 0.01 && d < 0.1 {
            near.push(v);
        } else if d > 1.0 {
            far.push(v);
        }
    }
    assert!(
        near.len() > 20 && far.len() > 1500,
        "{} {}",
        near.len(),
        far.len()
    );
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    let min = far.iter().copied().fold(1.0, f32::min);
    println!(
        "floor within 0.1 of the box: mean AO {:.3}; beyond 1.0: mean {:.4}, min {:.4}",
        mean(&near),
        mean(&far),
        min
    );
    assert!(mean(&near) < 0.9, "contact not darkened: {}", mean(&near));
    assert!(min > 0.99, "open floor darkened: min {min}");
}

#[test]
fn a_flat_plane_at_a_grazing_angle_occludes_nothing_even_at_the_edges() {
    let mut scene = common::empty_scene(192);
    *scene.render.pass_mut::<SsaoSettings>() = ssao_on();
    scene.objects = vec![common::constant_object(
        "plane",
        MeshData::plane(40.0, 40.0, 1.0),
        [0.5; 3],
        0.0,
        0.5,
        Transform::default(),
    )];
    scene.camera.target = Vec3::ZERO;
    scene.camera.phi_deg = 8.0; // 8° above the plane: depth changes fast across each pixel
    scene.camera.distance = 4.0;
    let (ao, pos) = ao_and_positions(&scene);
    let covered: Vec<f32> = ao
        .enumerate_pixels()
        .filter(|(i, j, _)| {
            let (x, y) = source_pixel(*i, *j);
            let p = pos.get_pixel(x, y);
            p[1].abs() < 1e-4 && (p[0] != 0.0 || p[2] != 0.0) // the plane, not the background
        })
        .map(|(_, _, v)| v[0])
        .collect();
    assert!(covered.len() > 96 * 30, "{}", covered.len());
    let min = covered.iter().copied().fold(1.0, f32::min);
    println!("grazing plane: {} pixels, min AO {min:.5}", covered.len());
    assert!(min >= 0.99, "self-occlusion of a flat plane: min AO {min}");
    assert!(ao.pixels().all(|p| p[0].is_finite()));
}

#[test]
fn objects_in_front_of_the_background_get_no_halo_and_no_nan() {
    let mut scene = common::empty_scene(128);
    *scene.render.pass_mut::<SsaoSettings>() = ssao_on();
    scene.objects = vec![common::constant_object(
        "sphere",
        MeshData::uv_sphere(1.0, 48, 24),
        [0.5; 3],
        0.0,
        0.5,
        Transform::default(),
    )];
    scene.camera.distance = 4.0;
    let (ao, pos) = ao_and_positions(&scene);
    assert!(ao
        .pixels()
        .all(|p| p[0].is_finite() && (0.0..=1.0).contains(&p[0])));
    let mut background = 0;
    for (i, j, v) in ao.enumerate_pixels() {
        let (x, y) = source_pixel(i, j);
        let p = pos.get_pixel(x, y);
        if p[0] == 0.0 && p[1] == 0.0 && p[2] == 0.0 {
            assert_eq!(v[0], 1.0, "background at {x},{y}");
            background += 1;
        }
    }
    assert!(background > 1200);
    // A lone convex sphere occludes itself nowhere (its silhouette included).
    let min = ao.pixels().map(|p| p[0]).fold(1.0, f32::min);
    assert!(min > 0.97, "a convex sphere darkened itself: min AO {min}");
}

#[test]
fn the_same_frame_twice_is_the_same_bytes() {
    let mut scene = floor_and_box();
    scene.render.width = 128;
    scene.render.height = 128;
    let mut r = common::renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let view = View::of(&scene, 0.0);
    let a = r.renderer().render(&gpu, &view).unwrap();
    let ao_a = r.renderer().read_output("ao").unwrap();
    let b = r.renderer().render(&gpu, &view).unwrap();
    let ao_b = r.renderer().read_output("ao").unwrap();
    assert_eq!(a.image.as_raw(), b.image.as_raw());
    assert_eq!(
        bytemuck_bits(ao_a.as_raw()),
        bytemuck_bits(ao_b.as_raw()),
        "AO differs between two identical frames"
    );
    // And the view shows it: the ao view is not blank, and SSAO changed the frame.
    let shown = r
        .renderer()
        .inspect(&gpu, &view, Inspect::named("ao").unwrap())
        .unwrap();
    let darkest = shown.image.pixels().map(|p| p[0]).min().unwrap();
    let ao_min = ao_a.pixels().map(|p| p[0]).fold(1.0, f32::min);
    println!("ao view: darkest {darkest}, buffer min {ao_min:.3}");
    assert!(
        darkest < 240 && darkest as f32 >= 255.0 * ao_min - 1.0,
        "{darkest} {ao_min}"
    );
    let mut off = view.clone();
    off.settings.pass_mut::<SsaoSettings>().enabled = false;
    let plain = r.renderer().render(&gpu, &off).unwrap();
    assert_ne!(plain.image.as_raw(), a.image.as_raw());
    assert!(r.renderer().read_output("ao").is_none(), "off: no buffer");
}

fn bytemuck_bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|f| f.to_bits()).collect()
}

/// A sphere on black, lit by `ambient` only or by one light only, with an AO map of
/// `occlusion`, in `layout`.
fn occlusion_scene(occlusion: f32, ambient: bool, layout: GBufferLayout) -> Scene {
    let mut scene = common::empty_scene(64);
    scene.render.gbuffer = layout;
    let mut o = common::constant_object(
        "sphere",
        MeshData::uv_sphere(1.0, 32, 16),
        [0.7, 0.5, 0.3],
        0.0,
        0.5,
        Transform::default(),
    );
    o.material.occlusion = ScalarMap::Constant(occlusion);
    scene.objects = vec![o];
    scene.camera.distance = 4.0;
    if ambient {
        scene.render.ambient = Vec3::new(0.6, 0.5, 0.4);
    } else {
        scene.lights.push(pbr_gl::Light::point(
            Vec3::new(2.0, 3.0, 4.0),
            Vec3::ONE,
            30.0,
        ));
    }
    scene
}

#[test]
fn an_ao_map_of_one_half_halves_the_ambient_term_exactly_and_leaves_lights_alone() {
    let mut r = common::renderer();
    let mut lum = |scene: &Scene| {
        let gpu = r.renderer().upload(scene).unwrap();
        r.renderer()
            .render(&gpu, &View::of(scene, 0.0))
            .unwrap()
            .luminance
    };
    for layout in [GBufferLayout::Paper, GBufferLayout::MaterialLayer] {
        let full = lum(&occlusion_scene(1.0, true, layout));
        let half = lum(&occlusion_scene(0.5, true, layout));
        let mut covered = 0;
        let background = image::Rgba([0.6f32, 0.5, 0.4, 1.0]);
        for (a, b) in full.pixels().zip(half.pixels()) {
            if *a != background {
                covered += 1;
                for c in 0..3 {
                    assert_eq!(b[c], a[c] * 0.5, "{layout}: {a:?} {b:?}");
                }
            }
        }
        assert!(covered > 1000, "{layout}: {covered}");
        // ambient · albedo · ao, against the CPU (paper layout: albedo is exact float).
        if layout == GBufferLayout::Paper {
            let p = half.get_pixel(32, 32);
            let want = [0.6f32 * 0.7 * 0.5, 0.5 * 0.5 * 0.5, 0.4 * 0.3 * 0.5];
            for c in 0..3 {
                assert!((p[c] - want[c]).abs() < 1e-6, "{p:?} {want:?}");
            }
        }
        // Direct light only: the AO map changes nothing.
        let lit = lum(&occlusion_scene(1.0, false, layout));
        let lit_half = lum(&occlusion_scene(0.5, false, layout));
        assert_eq!(lit.as_raw(), lit_half.as_raw(), "{layout}");
    }
}

/// The environment's light is darkened by SSAO exactly as the ambient term is: with a uniform
/// environment, on/off per pixel is the same ratio (the AO at that pixel) for both.
#[test]
fn ssao_darkens_the_environment_as_it_darkens_the_ambient_term() {
    use pbr_gl::scene::environment::{EnvSource, Environment};
    let render = |env: bool, ssao: bool| {
        let mut scene = floor_and_box();
        scene.render.pass_mut::<SsaoSettings>().enabled = ssao;
        if env {
            scene.environment = Some(Environment::new(EnvSource::Uniform([1.0; 3])));
        }
        let mut r = common::renderer();
        r.render(&scene, 0.0).unwrap().luminance
    };
    let (amb_on, amb_off) = (render(false, true), render(false, false));
    let (env_on, env_off) = (render(true, true), render(true, false));
    let (mut worst, mut darkened, mut covered) = (0f32, 0, 0);
    for (x, y, p) in env_off.enumerate_pixels() {
        let a = amb_off.get_pixel(x, y)[1];
        // Objects only (the background is the map, or the ambient colour, undarkened).
        if p[1] < 1e-3 || a < 1e-3 || (a - 2.0 * 0.8).abs() > 0.01 {
            continue;
        }
        covered += 1;
        let ao_ambient = amb_on.get_pixel(x, y)[1] / a;
        let ao_env = env_on.get_pixel(x, y)[1] / p[1];
        worst = worst.max((ao_env - ao_ambient).abs());
        if ao_env < 0.9 {
            darkened += 1;
        }
    }
    eprintln!("{covered} pixels, {darkened} darkened by more than 10%, worst difference of the ratios {worst:.2e}");
    assert!(covered > 10000 && darkened > 500, "{covered} {darkened}");
    assert!(worst < 2e-3, "{worst}");
}
