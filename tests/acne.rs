//! Shadows without acne under the viewer look's bias (both faces drawn into the map, a normal
//! offset and a slope-scaled depth bias): planes single-sided, double-sided and back to back
//! (a card: two coplanar faces facing apart), lit at 10°–80° by each kind of light, must come
//! out lit as without shadows; the contact shadow of a box on a floor must start within one
//! shadow-map texel of the box; and every Khronos sample model in the shared assets, lit from
//! the camera (so that nothing the camera sees is in shadow), must be lit as without shadows.

mod common;

use common::*;
use glam::Vec3;
use pbr_gl::scene::{Light, Look, MeshData, Transform};
use pbr_gl::Scene;

/// The luminance of every covered pixel, with the shadows on and off.
fn with_and_without(r: &mut pbr_gl::HeadlessRenderer, scene: &Scene) -> Vec<(f32, f32)> {
    let on = r.render(scene, 0.0).unwrap();
    let (layer_a, _) = r.renderer().read_gbuffer();
    let mut off_scene = scene.clone();
    for l in &mut off_scene.lights {
        l.shadow = false;
    }
    let off = r.render(&off_scene, 0.0).unwrap();
    let mut out = Vec::new();
    for (x, y, p) in layer_a.enumerate_pixels() {
        if p[3] == 0.0 && p[0] == 0.0 && p[1] == 0.0 && p[2] == 0.0 {
            continue;
        }
        let (a, b) = (on.luminance.get_pixel(x, y), off.luminance.get_pixel(x, y));
        let l = |q: &image::Rgba<f32>| q[0] + q[1] + q[2];
        if l(b) > 1e-4 {
            out.push((l(a), l(b)));
        }
    }
    out
}

/// The share of pixels darker with shadows than without by more than 3%, and the mean ratio.
fn acne(pairs: &[(f32, f32)]) -> (f64, f64) {
    let dark = pairs.iter().filter(|(a, b)| *a < 0.97 * *b).count();
    let mean = pairs.iter().map(|(a, b)| (*a / *b) as f64).sum::<f64>() / pairs.len() as f64;
    (dark as f64 / pairs.len() as f64, mean)
}

fn viewer_scene(size: u32) -> Scene {
    let mut s = empty_scene(size);
    s.render = pbr_gl::RenderSettings {
        width: size,
        height: size,
        ambient: Vec3::ZERO,
        aa: pbr_gl::scene::Antialiasing::None,
        ..Look::Viewer.settings()
    };
    s
}

#[test]
fn planes_lit_at_any_angle_by_any_light_show_no_acne() {
    let mut r = renderer();
    let mut worst = (0.0f64, String::new());
    for (kind, sides) in [
        ("single-sided", 0),
        ("double-sided", 1),
        ("back to back", 2),
    ] {
        for elevation in [10.0f32, 30.0, 55.0, 80.0] {
            for light in ["directional", "spot", "point"] {
                let mut s = viewer_scene(128);
                let plane = || MeshData::plane(4.0, 4.0, 1.0);
                let mut top =
                    constant_object("top", plane(), [0.8; 3], 0.0, 0.6, Transform::default());
                top.material.double_sided = sides == 1;
                s.objects.push(top);
                if sides == 2 {
                    let mut under = constant_object(
                        "under",
                        plane(),
                        [0.8; 3],
                        0.0,
                        0.6,
                        Transform {
                            rotate_deg: Vec3::new(180.0, 0.0, 0.0),
                            ..Transform::default()
                        },
                    );
                    under.material.double_sided = false;
                    s.objects.push(under);
                }
                // The light comes from azimuth 30°, `elevation` above the plane; the camera
                // looks down from the other side at 50°.
                let to_light = pbr_gl::scene::direction(30.0, elevation);
                s.lights.push(match light {
                    "directional" => Light::directional(-to_light, Vec3::ONE, 3.0),
                    "spot" => Light::spot(to_light * 6.0, -to_light, 30.0, 40.0, Vec3::ONE, 100.0),
                    _ => Light::point(to_light * 6.0, Vec3::ONE, 100.0),
                });
                s.camera = pbr_gl::Camera {
                    theta_deg: 210.0,
                    phi_deg: 50.0,
                    distance: 5.0,
                    ..pbr_gl::Camera::default()
                };
                let pairs = with_and_without(&mut r, &s);
                assert!(
                    pairs.len() > 2000,
                    "{kind} {light} {elevation}°: the plane covers {} pixels",
                    pairs.len()
                );
                let (dark, mean) = acne(&pairs);
                let what = format!("{kind}, {light} at {elevation}°: {:.2}% of pixels darker by > 3%, mean ratio {mean:.4}", dark * 100.0);
                if dark >= worst.0 {
                    worst = (dark, what.clone());
                }
                assert!(dark < 0.005 && mean > 0.99, "{what}");
            }
        }
    }
    eprintln!("worst: {}", worst.1);
}

/// The paper's settings (front faces culled, no bias) on the same card: the test can fail.
#[test]
fn without_the_bias_a_card_has_acne() {
    let mut r = renderer();
    let mut s = viewer_scene(128);
    s.render.shadow = pbr_gl::scene::ShadowSettings {
        map_size: 2048,
        ..Default::default()
    };
    for (name, rot) in [("top", 0.0), ("under", 180.0)] {
        let mut o = constant_object(
            name,
            MeshData::plane(4.0, 4.0, 1.0),
            [0.8; 3],
            0.0,
            0.6,
            Transform {
                rotate_deg: Vec3::new(rot, 0.0, 0.0),
                ..Transform::default()
            },
        );
        o.material.double_sided = false;
        s.objects.push(o);
    }
    let to_light = pbr_gl::scene::direction(30.0, 30.0);
    s.lights.push(Light::directional(-to_light, Vec3::ONE, 3.0));
    s.camera = pbr_gl::Camera {
        theta_deg: 210.0,
        phi_deg: 50.0,
        distance: 5.0,
        ..pbr_gl::Camera::default()
    };
    let (dark, _) = acne(&with_and_without(&mut r, &s));
    eprintln!(
        "paper's settings on a card: {:.1}% of pixels darker by > 3%",
        dark * 100.0
    );
    assert!(dark > 0.05, "{dark}");
}

/// Peter-panning: on the default scene under one directional light at 40°, with the viewer
/// look's shadow settings, every floor pixel whose ray to the light meets an object more than
/// one shadow-map texel away (world units, the map covering the scene's bounding sphere), and
/// is not on the shadow's outline, must be in shadow — computed by a CPU ray cast, independent
/// of the GPU. The widest lit gap, along the ray, is printed in texels.
#[test]
fn the_contact_shadow_starts_within_a_texel_of_the_object() {
    let viewer = Look::Viewer.settings().shadow;
    let (checked, lit_in_shadow, widest) = contact_gap(viewer);
    assert!(checked > 200, "{checked}");
    assert!(lit_in_shadow == 0, "{lit_in_shadow} of {checked}");
    assert!(widest < 1.0, "a lit gap of {widest:.2} texels at a contact");
    // The check can fail: ten times the bias opens a gap.
    let (_, lit, widest) = contact_gap(pbr_gl::scene::ShadowSettings {
        bias_normal: viewer.bias_normal * 10.0,
        bias_slope: viewer.bias_slope * 10.0,
        bias_constant: viewer.bias_constant * 10.0,
        ..viewer
    });
    assert!(
        lit > 0 && widest > 1.0,
        "ten times the bias: {lit} lit, {widest:.2} texels"
    );
}

/// (floor pixels checked, of them lit, the widest lit gap in texels) under `shadow`.
fn contact_gap(shadow: pbr_gl::scene::ShadowSettings) -> (u32, u32, f64) {
    use glam::DVec3;
    let mut s = Scene::default_scene().unwrap();
    s.render.width = 192;
    s.render.height = 192;
    let map = s.render.shadow.map_size;
    s.render.shadow = pbr_gl::scene::ShadowSettings {
        map_size: map,
        ..shadow
    };
    s.render.ambient = Vec3::ZERO;
    s.orbit = None;
    let to_light = pbr_gl::scene::direction(-30.0, 40.0);
    s.lights = vec![Light::directional(-to_light, Vec3::ONE, 3.0)];
    let (lo, hi) = s.bounds();
    let texel = (hi - lo).length() as f64 * 1.01 / map as f64; // 2r / size
    let mut r = renderer();
    let on = r.render(&s, 0.0).unwrap();
    let (layer_a, layer_b) = r.renderer().read_gbuffer();
    let mut off_scene = s.clone();
    off_scene.lights[0].shadow = false;
    let off = r.render(&off_scene, 0.0).unwrap();
    let boxes: Vec<(DVec3, DVec3)> = s.objects[1..]
        .iter()
        .map(|o| {
            let m = o.model_matrix();
            let (a, b) = o.mesh.bounds();
            let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for i in 0..8 {
                let c = Vec3::new(
                    if i & 1 == 0 { a.x } else { b.x },
                    if i & 2 == 0 { a.y } else { b.y },
                    if i & 4 == 0 { a.z } else { b.z },
                );
                let w = m.transform_point3(c);
                (lo, hi) = (lo.min(w), hi.max(w));
            }
            (lo.as_dvec3(), hi.as_dvec3())
        })
        .collect();
    let occluders = Scene {
        objects: s.objects[1..].to_vec(),
        ..Scene::default()
    };
    let dir = to_light.as_dvec3();
    let (mut checked, mut lit_in_shadow, mut widest) = (0, 0, 0.0f64);
    for (x, y, a) in layer_a.enumerate_pixels() {
        let b = layer_b.get_pixel(x, y);
        // Floor pixels: world y near the floor's, normal up.
        let n = DVec3::new(a[3] as f64, b[0] as f64, b[1] as f64);
        if n.length() < 0.5 || n.normalize().y < 0.9 || (a[1] as f64 - lo.y as f64).abs() > 0.05 {
            continue;
        }
        let p = DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64);
        let far = p + dir * 100.0;
        if !boxes
            .iter()
            .any(|(l, h)| segment_hits_box(p, far, *l, *h, 1e-3))
        {
            continue;
        }
        let Some(hit) = raycast(&occluders, p, dir, 100.0) else {
            continue;
        };
        // Well inside the shadow, not on its outline (where the map's 2x2 filter is half lit):
        // rays 1.5 texels to each side across the light meet an occluder too.
        let u = dir.cross(DVec3::Y).normalize();
        let w = dir.cross(u);
        if [u, -u, w, -w]
            .iter()
            .any(|o| raycast(&occluders, p + *o * 1.5 * texel, dir, 100.0).is_none())
        {
            continue;
        }
        let (with, without) = (
            on.luminance.get_pixel(x, y)[1],
            off.luminance.get_pixel(x, y)[1],
        );
        if without <= 1e-4 {
            continue;
        }
        let lit = with > 0.5 * without;
        if lit {
            widest = widest.max(hit.t / texel);
        }
        if hit.t > texel {
            checked += 1;
            lit_in_shadow += lit as u32;
        }
    }
    eprintln!(
        "{checked} floor pixels shadowed by the CPU more than a texel ({texel:.4}) from their occluder; \
         {lit_in_shadow} of them lit on the GPU; the widest lit gap: {widest:.2} texels"
    );
    (checked, lit_in_shadow, widest)
}

/// The Khronos sample models in the shared assets, each in the viewer look with one
/// directional light from the camera's side (travelling along the view, so that nothing the
/// camera sees is shadowed but at silhouettes): at most 1% of the pixels may come out darker
/// with shadows than without by more than 3%.
#[test]
fn khronos_sample_models_show_no_acne() {
    let Some(shared) = shared_assets("khronos_sample_models_show_no_acne") else {
        return;
    };
    let mut r = renderer();
    for file in KHRONOS_MODELS {
        let mut s = Scene::from_gltf(shared.join("khronos-gltf").join(file), None)
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        let aspect = s.render.width as f32 / s.render.height as f32;
        s.render.height = 160;
        s.render.width = (160.0 * aspect).round() as u32;
        s.render.aa = pbr_gl::scene::Antialiasing::None;
        s.environment = None;
        let to_light = (s.camera.eye() - s.camera.target).normalize();
        s.lights = vec![Light::directional(-to_light, Vec3::ONE, 3.0)];
        let pairs = with_and_without(&mut r, &s);
        let (dark, mean) = acne(&pairs);
        // What each part of the bias does, for docs/shadows.md: without the normal offset,
        // without the slope-scaled depth bias.
        let mut part = |f: &dyn Fn(&mut pbr_gl::scene::ShadowSettings)| {
            let mut t = s.clone();
            f(&mut t.render.shadow);
            acne(&with_and_without(&mut r, &t)).0 * 100.0
        };
        let no_normal = part(&|b| b.bias_normal = 0.0);
        let no_slope = part(&|b| b.bias_slope = 0.0);
        eprintln!(
            "{file}: {} pixels, {:.2}% darker by > 3% (without the normal offset {no_normal:.2}%, without the slope bias {no_slope:.2}%), mean ratio {mean:.4}",
            pairs.len(),
            dark * 100.0
        );
        assert!(pairs.len() > 1000, "{file}: {} pixels lit", pairs.len());
        assert!(
            dark < 0.01,
            "{file}: {:.2}% of the pixels have acne",
            dark * 100.0
        );
    }
}
