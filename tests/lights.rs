//! Spot and directional lights, point lights inside the scene (cube shadow maps), and many
//! shadowed lights at once: against the CPU mirror (`lights::shade`) and CPU ray casts.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use pbr_gl::reference::{lights, lights::Surface};
use pbr_gl::scene::{MeshData, Transform};
use pbr_gl::{Light, Scene, View};

fn floor(size: f32) -> pbr_gl::Object {
    constant_object(
        "floor",
        MeshData::plane(size, size, 1.0),
        [0.5, 0.5, 0.5],
        0.0,
        0.7,
        Transform::default(),
    )
}

fn block(name: &str, size: Vec3, at: Vec3) -> pbr_gl::Object {
    constant_object(
        name,
        MeshData::cuboid(size),
        [0.5, 0.5, 0.5],
        0.0,
        0.7,
        Transform {
            translate: at,
            ..Default::default()
        },
    )
}

fn floor_surface(p: DVec3) -> Surface {
    Surface {
        p,
        n: DVec3::Y,
        albedo: DVec3::splat(0.5),
        metalness: 0.0,
        roughness: 0.7,
    }
}

#[test]
fn a_point_light_between_two_boxes_shadows_the_floor_on_both_sides() {
    let mut s = empty_scene(128);
    s.objects = vec![
        floor(10.0),
        block("left", Vec3::ONE, Vec3::new(-1.5, 0.5, 0.0)),
        block("right", Vec3::ONE, Vec3::new(1.5, 0.5, 0.0)),
    ];
    let light = Light::point(Vec3::new(0.0, 0.6, 0.0), Vec3::ONE, 10.0);
    s.lights = vec![light];
    s.camera.theta_deg = 90.0;
    s.camera.phi_deg = 80.0;
    s.camera.distance = 14.0;
    // The light is inside the scene: this must be the cube map.
    let gpu_center = Vec3::ZERO;
    assert!(matches!(
        pbr_gl::render::shadow::plan(&light, gpu_center, 5.0),
        pbr_gl::render::shadow::ShadowProjection::Cube { .. }
    ));
    let frame = renderer().render(&s, 0.0).unwrap();
    let eye = s.camera.eye().as_dvec3();
    let lp = light.position.as_dvec3();
    let boxes = [
        (DVec3::new(-2.0, 0.0, -0.5), DVec3::new(-1.0, 1.0, 0.5)),
        (DVec3::new(1.0, 0.0, -0.5), DVec3::new(2.0, 1.0, 0.5)),
    ];
    let (mut umbra, mut lit) = ([0; 2], 0);
    for y in 0..128 {
        for x in 0..128 {
            let (o, d) = pixel_ray(&s, x, y);
            let Some(hit) = raycast(&s, o, d, 1e9) else {
                continue;
            };
            if hit.object != 0 {
                continue;
            }
            let g = frame.luminance.get_pixel(x, y)[0] as f64;
            let shrunk = |b: &(DVec3, DVec3)| segment_hits_box(hit.p, lp, b.0, b.1, -0.15);
            let grown = |b: &(DVec3, DVec3)| segment_hits_box(hit.p, lp, b.0, b.1, 0.15);
            if let Some(side) = boxes.iter().position(shrunk) {
                assert_eq!(g, 0.0, "floor {x},{y} behind box {side} is lit ({g})");
                umbra[side] += 1;
            } else if !boxes.iter().any(grown) {
                let cpu = lights::shade(&floor_surface(hit.p), eye, &light).x;
                assert!(
                    (g - cpu).abs() <= 1e-3 * cpu + 1e-5,
                    "{x},{y}: GPU {g} vs CPU {cpu}"
                );
                lit += 1;
            }
        }
    }
    eprintln!("umbra behind each box {umbra:?}, lit {lit}");
    assert!(
        umbra.iter().all(|&n| n >= 30) && lit >= 1000,
        "{umbra:?} {lit}"
    );
}

#[test]
fn a_spot_light_gives_nothing_outside_its_cone_and_the_mirror_inside() {
    let mut s = empty_scene(128);
    s.objects = vec![floor(10.0)];
    let spot = Light::spot(
        Vec3::new(0.0, 4.0, 0.0),
        Vec3::NEG_Y,
        15.0,
        25.0,
        Vec3::new(1.0, 0.9, 0.8),
        40.0,
    );
    s.lights = vec![spot];
    s.camera.theta_deg = 90.0;
    s.camera.phi_deg = 70.0;
    s.camera.distance = 12.0;
    let frame = renderer().render(&s, 0.0).unwrap();
    let eye = s.camera.eye().as_dvec3();
    let (mut outside, mut inside, mut between) = (0, 0, 0);
    for y in 0..128 {
        for x in 0..128 {
            let (o, d) = pixel_ray(&s, x, y);
            let Some(hit) = raycast(&s, o, d, 1e9) else {
                continue;
            };
            let g = frame.luminance.get_pixel(x, y).0;
            let angle = (-(spot.position.as_dvec3() - hit.p)
                .normalize()
                .dot(DVec3::NEG_Y))
            .acos()
            .to_degrees();
            let cpu = lights::shade(&floor_surface(hit.p), eye, &spot);
            if angle > 25.5 {
                assert_eq!(g[..3], [0.0; 3], "{x},{y} at {angle:.1}° lit");
                outside += 1;
            } else {
                for c in 0..3 {
                    assert!(
                        (g[c] as f64 - cpu[c]).abs() <= 1e-3 * cpu[c] + 1e-5,
                        "{x},{y} at {angle:.1}°: {g:?} vs {cpu}"
                    );
                }
                if angle < 14.5 {
                    // Inside the inner cone: the full amount, as an unrestricted point light gives.
                    let full = lights::shade(
                        &floor_surface(hit.p),
                        eye,
                        &Light::point(spot.position, spot.color, spot.intensity),
                    );
                    assert!((cpu - full).abs().max_element() < 1e-12);
                    inside += 1;
                } else {
                    between += 1;
                }
            }
        }
    }
    eprintln!("outside {outside}, inside {inside}, between {between}");
    assert!(outside > 1000 && inside > 100 && between > 100);
}

#[test]
fn a_directional_light_casts_a_shadow_of_length_h_over_tan_e() {
    let (h, elevation) = (1.0f32, 35.0f32);
    let mut s = empty_scene(256);
    s.render.shadow.map_size = 2048;
    s.objects = vec![
        floor(6.0),
        block("pole", Vec3::new(0.1, h, 0.1), Vec3::new(0.0, h / 2.0, 0.0)),
    ];
    let e = elevation.to_radians();
    let sun = Light::directional(Vec3::new(e.cos(), -e.sin(), 0.0), Vec3::ONE, 3.0);
    s.lights = vec![sun];
    s.camera.target = Vec3::new(1.0, 0.0, 0.0);
    s.camera.theta_deg = 90.0;
    s.camera.phi_deg = 89.9;
    s.camera.distance = 8.0;
    let mut r = renderer();
    let frame = r.render(&s, 0.0).unwrap();
    let (layer_a, _) = r.renderer().read_gbuffer();
    // Along the image row through z = 0, from the pole outwards (+X), find where the shadow ends.
    let row = (0..256u32)
        .min_by(|&a, &b| {
            let za = layer_a.get_pixel(128, a)[2].abs();
            let zb = layer_a.get_pixel(128, b)[2].abs();
            za.total_cmp(&zb)
        })
        .unwrap();
    let xs: Vec<(f32, f32)> = (0..256u32)
        .map(|x| {
            (
                layer_a.get_pixel(x, row)[0],
                frame.luminance.get_pixel(x, row)[0],
            )
        })
        .collect();
    let pixel = (xs[200].0 - xs[199].0).abs();
    let end = xs
        .iter()
        .filter(|(x, lum)| *x > 0.06 && *lum < 0.5 * xs.iter().map(|p| p.1).fold(0.0, f32::max))
        .map(|(x, _)| *x)
        .fold(f32::MIN, f32::max);
    let length = end - 0.05; // from the pole's lit face
    let expected = h / e.tan();
    eprintln!("shadow length {length:.4}, expected {expected:.4}, pixel {pixel:.4}");
    assert!(
        (length - expected).abs() <= 2.0 * pixel,
        "{length} vs {expected} (pixel {pixel})"
    );
}

#[test]
fn fifty_shadowed_lights_of_all_kinds_add_up() {
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 48;
    scene.render.height = 48;
    scene.render.ambient = Vec3::ZERO;
    scene.orbit = None;
    let mut lights = Vec::new();
    for i in 0..50 {
        let t = i as f32;
        let pos = Vec3::new(
            3.0 * (t * 0.7).cos(),
            0.5 + 4.0 * ((t * 0.3).sin() * 0.5 + 0.5),
            3.0 * (t * 0.7).sin(),
        );
        let c = Vec3::new(
            0.5 + 0.5 * (t * 1.3).sin().abs(),
            0.7,
            0.5 + 0.5 * (t * 0.9).cos().abs(),
        );
        lights.push(match i % 3 {
            0 => Light::point(pos * if i % 2 == 0 { 0.3 } else { 1.0 }, c, 3.0), // some inside: cube maps
            1 => Light::spot(pos, -pos, 20.0, 35.0, c, 5.0),
            _ => Light::directional(-pos, c, 0.05),
        });
    }
    let mut r = renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let view = |lights: Vec<Light>| View {
        camera: scene.camera,
        settings: scene.render.clone(),
        lights,
    };
    let all = r
        .renderer()
        .render(&gpu, &view(lights.clone()))
        .unwrap()
        .luminance;
    let mut sum = vec![0f32; all.as_raw().len()];
    for l in &lights {
        let one = r
            .renderer()
            .render(&gpu, &view(vec![*l]))
            .unwrap()
            .luminance;
        for (s, v) in sum.iter_mut().zip(one.as_raw()) {
            *s += v;
        }
    }
    let mut lit = 0;
    for (i, (a, s)) in all.as_raw().iter().zip(&sum).enumerate() {
        if i % 4 == 3 {
            continue; // alpha counts passes
        }
        assert!(
            (a - s).abs() <= 1e-5 * s.abs() + 1e-7,
            "component {i}: {a} vs {s}"
        );
        lit += (*s > 0.0) as usize;
    }
    assert!(lit > all.as_raw().len() / 2, "{lit}");
}

#[test]
fn the_single_pass_mode_gives_the_per_light_luminance() {
    use pbr_gl::scene::{LightingMode, ShadowFilter};
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 64;
    scene.render.height = 64;
    let mut lights = scene.lights_at(0.0);
    // Beyond the rig: more than one batch of 32, spot, directional, an unshadowed light, a cube-map light.
    for i in 0..30 {
        let t = i as f32;
        let pos = Vec3::new(5.0 * (t * 0.9).cos(), 3.0 + t * 0.2, 5.0 * (t * 0.9).sin());
        lights.push(Light::spot(
            pos,
            -pos,
            15.0,
            30.0,
            Vec3::new(1.0, 0.8, 0.6),
            15.0,
        ));
    }
    lights.push(Light::directional(
        Vec3::new(-1.0, -2.0, -0.5),
        Vec3::new(0.6, 0.7, 1.0),
        0.3,
    ));
    let mut unshadowed = Light::point(Vec3::new(0.0, 4.0, 3.0), Vec3::ONE, 10.0);
    unshadowed.shadow = false;
    lights.push(unshadowed);
    lights.push(Light::point(Vec3::new(0.0, 0.8, 0.0), Vec3::ONE, 3.0)); // inside: cube map
    assert!(lights.len() > 32);
    let mut r = renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    for filter in [
        ShadowFilter::Hardware,
        ShadowFilter::Poisson {
            taps: 8,
            radius: 1.5,
        },
    ] {
        let mut settings = scene.render.clone();
        settings.shadow.filter = filter;
        let mut render = |mode| {
            settings.lighting = mode;
            let view = View {
                camera: scene.camera,
                settings: settings.clone(),
                lights: lights.clone(),
            };
            r.renderer().render(&gpu, &view).unwrap().luminance
        };
        let per_light = render(LightingMode::PerLight);
        let single = render(LightingMode::SinglePass);
        let mut worst = 0.0f32;
        for (i, (a, b)) in per_light.as_raw().iter().zip(single.as_raw()).enumerate() {
            if i % 4 == 3 {
                continue; // alpha counts passes, which differ
            }
            assert!(
                (a - b).abs() <= 1e-5 * a.abs() + 1e-6,
                "{filter:?} component {i}: {a} vs {b}"
            );
            worst = worst.max((a - b).abs() / a.abs().max(1e-6));
        }
        eprintln!("{filter:?}: worst relative difference {worst:.2e}");
    }
}

#[test]
fn two_hundred_frames_create_no_gl_objects() {
    let mut s = empty_scene(32);
    s.objects = vec![floor(6.0), block("b", Vec3::ONE, Vec3::new(0.0, 0.5, 0.0))];
    s.lights = vec![
        Light::point(Vec3::new(0.0, 1.5, 0.0), Vec3::ONE, 5.0), // inside: cube map
        Light::point(Vec3::new(8.0, 8.0, 8.0), Vec3::ONE, 50.0), // outside: 2D map
        Light::spot(
            Vec3::new(2.0, 4.0, 1.0),
            Vec3::new(-2.0, -4.0, -1.0),
            20.0,
            30.0,
            Vec3::ONE,
            20.0,
        ),
        Light::directional(Vec3::new(-1.0, -2.0, -0.5), Vec3::ONE, 1.0),
    ];
    let mut r = renderer();
    let gpu = r.renderer().upload(&s).unwrap();
    // The next names GL would hand out: a leak makes them grow.
    let probe = |r: &mut pbr_gl::HeadlessRenderer| pbr_gl::gl::next_names(r.renderer().gl());
    let view = View::of(&s, 0.0);
    r.renderer().render(&gpu, &view).unwrap();
    // Two probes in a row show what the probe itself moves (Mesa does not hand a deleted name
    // out again at once); 200 frames between two more probes must move them no further.
    let p0 = probe(&mut r);
    let p1 = probe(&mut r);
    for i in 0..200 {
        let mut v = view.clone();
        v.lights[0].position.x = (i as f32 * 0.01).sin();
        r.renderer().render(&gpu, &v).unwrap();
    }
    let p2 = probe(&mut r);
    let step = |a: (u32, u32, u32), b: (u32, u32, u32)| (b.0 - a.0, b.1 - a.1, b.2 - a.2);
    assert_eq!(
        step(p1, p2),
        step(p0, p1),
        "GL objects were created during the frames: {p0:?} {p1:?} {p2:?}"
    );
}
