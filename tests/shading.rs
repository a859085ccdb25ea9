//! GPU luminance against independent CPU computation: the Cook-Torrance mirror (src/brdf.rs)
//! evaluated at points found by a CPU ray caster, additivity of lights, shadows, and colour.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use pbr_gl::reference::{brdf, lights, tonemap};
use pbr_gl::scene::{MeshData, OrbitRig, Shading, Transform};
use pbr_gl::{Gamma, Light, Scene};

/// A floor (dielectric) and a back wall (metal), flat and of constant material.
fn floor_and_wall(size: u32) -> Scene {
    let mut s = empty_scene(size);
    s.objects.push(constant_object(
        "floor",
        MeshData::plane(4.0, 4.0, 1.0),
        [0.8, 0.5, 0.3],
        0.0,
        0.45,
        Transform::default(),
    ));
    s.objects.push(constant_object(
        "wall",
        MeshData::plane(4.0, 2.0, 1.0),
        [0.9, 0.64, 0.54],
        1.0,
        0.3,
        Transform {
            translate: Vec3::new(0.0, 1.0, -1.0),
            rotate_deg: Vec3::new(90.0, 0.0, 0.0),
            ..Default::default()
        },
    ));
    s.camera.distance = 5.0;
    s.camera.target = Vec3::new(0.0, 0.5, 0.0);
    s.camera.theta_deg = 70.0;
    s.camera.phi_deg = 25.0;
    s.render.ambient = Vec3::new(0.05, 0.04, 0.1);
    s
}

fn albedo_metal_rough(scene: &Scene, i: usize) -> (DVec3, f64, f64) {
    use pbr_gl::scene::{ColorMap, ScalarMap};
    let m = &scene.objects[i].material;
    let ColorMap::Constant(a) = m.albedo else {
        panic!("constant albedo")
    };
    let ScalarMap::Constant(met) = m.metalness else {
        panic!()
    };
    let ScalarMap::Constant(r) = m.roughness else {
        panic!()
    };
    (Vec3::from_array(a).as_dvec3(), met as f64, r as f64)
}

/// Renders and compares every pixel whose CPU hit and GPU G-buffer position agree.
fn check_against_cpu(scene: &Scene) {
    let mut r = renderer();
    let frame = r.render(scene, 0.0).unwrap();
    let (layer_a, _) = r.renderer().read_gbuffer();
    let lights = scene.lights_at(0.0);
    let eye = scene.camera.eye().as_dvec3();
    let ambient = scene.render.ambient.as_dvec3();
    let (mut compared, mut covered, mut worst) = (0, 0, 0.0f64);
    for y in 0..scene.render.height {
        for x in 0..scene.render.width {
            let (o, d) = pixel_ray(scene, x, y);
            let gpu = frame.luminance.get_pixel(x, y).0;
            let gpu = DVec3::new(gpu[0] as f64, gpu[1] as f64, gpu[2] as f64);
            let Some(hit) = raycast(scene, o, d, 1e9) else {
                // Background: exactly the ambient colour.
                let g = layer_a.get_pixel(x, y).0;
                if g == [0.0; 4] {
                    assert!(
                        (gpu - ambient).abs().max_element() < 1e-6,
                        "background at {x},{y}: {gpu}"
                    );
                }
                continue;
            };
            covered += 1;
            // Skip silhouette pixels, where rasterization and the ray disagree on the surface.
            let g = layer_a.get_pixel(x, y).0;
            let gp = DVec3::new(g[0] as f64, g[1] as f64, g[2] as f64);
            if (gp - hit.p).length() > 1e-3 {
                continue;
            }
            let (albedo, metal, rough) = albedo_metal_rough(scene, hit.object);
            let mut cpu = ambient * albedo;
            for l in &lights {
                let surface = lights::Surface {
                    p: hit.p,
                    n: hit.n,
                    albedo,
                    metalness: metal,
                    roughness: rough,
                };
                cpu += match scene.render.shading {
                    Shading::Pbr => lights::point_light(
                        &surface,
                        eye,
                        l.position.as_dvec3(),
                        (l.color * l.intensity).as_dvec3(),
                    ),
                    Shading::Phong => {
                        let (dir, d2) = lights::towards(hit.p, l.position.as_dvec3());
                        let v = (eye - hit.p).normalize();
                        // The object's own parameters where given, else converted.
                        let own = scene.objects[hit.object].material.phong;
                        let (kd, ks, n) = brdf::phong_params(albedo, metal, rough);
                        let kd = own.diffuse.map_or(kd, |c| Vec3::from_array(c).as_dvec3());
                        let ks = own.specular.map_or(ks, |c| Vec3::from_array(c).as_dvec3());
                        let n = own.shininess.map_or(n, |x| x as f64);
                        let (diffuse, specular) =
                            brdf::blinn_phong(hit.n.normalize(), v, dir, kd, ks, n);
                        (diffuse + specular) * (l.color * l.intensity).as_dvec3() / d2
                    }
                };
            }
            let err = (gpu - cpu).abs();
            let tol = cpu.abs() * 1e-3 + DVec3::splat(1e-5);
            assert!(
                err.cmple(tol).all(),
                "pixel {x},{y} (object {}): GPU {gpu} vs CPU {cpu}",
                scene.objects[hit.object].name
            );
            worst = worst.max((err / cpu.abs().max(DVec3::splat(1e-3))).max_element());
            compared += 1;
        }
    }
    eprintln!("compared {compared} of {covered} covered pixels; worst relative error {worst:.2e}");
    assert!(
        covered > 0 && compared as f64 > 0.9 * covered as f64,
        "{compared} of {covered}"
    );
}

#[test]
fn one_light_matches_the_cpu_mirror_at_every_covered_pixel() {
    let mut s = floor_and_wall(96);
    s.lights.push(Light::point(
        Vec3::new(1.0, 2.5, 1.5),
        Vec3::new(1.0, 0.9, 0.8),
        20.0,
    ));
    check_against_cpu(&s);
}

/// The Blinn-Phong comparison mode against its CPU mirror (`brdf::phong_shading`).
#[test]
fn phong_mode_matches_its_cpu_mirror_at_every_covered_pixel() {
    check_against_cpu(&phong_scene());
}

/// The floor and wall in Blinn-Phong under one warm point light.
fn phong_scene() -> Scene {
    let mut s = floor_and_wall(96);
    s.render.shading = Shading::Phong;
    s.lights.push(Light::point(
        Vec3::new(1.0, 2.5, 1.5),
        Vec3::new(1.0, 0.9, 0.8),
        20.0,
    ));
    s
}

/// Objects' own Blinn-Phong parameters (`[[object]] phong = { … }`): one object with all
/// three, one with only a shininess, against the CPU's Blinn-Phong with the same; with the
/// material-layer G-buffer they are refused, not silently converted.
#[test]
fn objects_own_phong_parameters_match_the_cpu_at_every_covered_pixel() {
    let mut s = phong_scene();
    s.objects[0].material.phong = pbr_gl::scene::Phong {
        diffuse: Some([0.1, 0.3, 0.7]),
        specular: Some([0.9, 0.9, 0.2]),
        shininess: Some(24.0),
    };
    s.objects[1].material.phong.shininess = Some(3.0);
    check_against_cpu(&s);
    let mut r = renderer();
    let plain = {
        let mut p = s.clone();
        p.objects[0].material.phong = Default::default();
        p.objects[1].material.phong = Default::default();
        r.render(&p, 0.0).unwrap().luminance
    };
    let own = r.render(&s, 0.0).unwrap().luminance;
    assert!(
        plain.as_raw() != own.as_raw(),
        "the parameters change the frame"
    );
    s.render.gbuffer = pbr_gl::scene::GBufferLayout::MaterialLayer;
    let e = r.render(&s, 0.0).err().expect("refused").to_string();
    assert!(e.contains("phong") && e.contains("paper"), "{e}");
}

#[test]
fn several_lights_match_the_cpu_mirror_at_every_covered_pixel() {
    let mut s = floor_and_wall(96);
    s.lights.push(Light::point(
        Vec3::new(-1.5, 1.2, 0.5),
        Vec3::new(1.0, 0.2, 0.1),
        8.0,
    ));
    s.orbit = Some(OrbitRig {
        count: 3,
        radius: 2.0,
        center: Vec3::new(0.0, 0.0, 1.5),
        elevation_deg: 40.0,
        swing_deg: 10.0,
        intensity: 60.0,
        ..Default::default()
    });
    // Keep every light in front of the wall and above the floor (so nothing is shadowed).
    for l in s.lights_at(0.0) {
        assert!(l.position.z > -1.0 && l.position.y > 0.0, "{l:?}");
    }
    check_against_cpu(&s);
}

#[test]
fn lights_add_exactly() {
    let mut r = renderer();
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 128;
    scene.render.height = 128;
    scene.render.ambient = Vec3::ZERO;
    let all = scene.lights_at(0.0);
    assert!(all.len() >= 2);
    let gpu = r.renderer().upload(&scene).unwrap();
    let mut render = |lights: Vec<Light>| {
        let view = pbr_gl::View {
            camera: scene.camera,
            settings: scene.render.clone(),
            lights,
        };
        r.renderer().render(&gpu, &view).unwrap().luminance
    };
    let a = render(vec![all[0]]);
    let b = render(vec![all[1]]);
    let ab = render(vec![all[0], all[1]]);
    let mut nonzero = 0;
    for ((pa, pb), pab) in a.pixels().zip(b.pixels()).zip(ab.pixels()) {
        for c in 0..3 {
            let sum = pa[c] + pb[c];
            assert!(
                (pab[c] - sum).abs() <= 1e-6 * sum.abs() + 1e-12,
                "{} vs {sum}",
                pab[c]
            );
            if pa[c] > 0.0 && pb[c] > 0.0 {
                nonzero += 1;
            }
        }
    }
    assert!(
        nonzero > 1000,
        "the two lights should overlap on many pixels ({nonzero})"
    );
}

/// A floor and a floating slab, with two lights on opposite sides.
fn shadow_scene() -> (Scene, [Light; 2]) {
    let mut s = empty_scene(128);
    s.objects.push(constant_object(
        "floor",
        MeshData::plane(8.0, 8.0, 1.0),
        [0.5, 0.5, 0.5],
        0.0,
        0.8,
        Transform::default(),
    ));
    s.objects.push(constant_object(
        "slab",
        MeshData::cuboid(Vec3::new(1.0, 0.2, 1.0)),
        [0.5, 0.5, 0.5],
        0.0,
        0.8,
        Transform {
            translate: Vec3::new(0.0, 1.5, 0.0),
            ..Default::default()
        },
    ));
    s.camera.theta_deg = 90.0;
    s.camera.phi_deg = 80.0;
    s.camera.distance = 10.0;
    let lights = [
        Light::point(Vec3::new(2.5, 5.0, 0.5), Vec3::ONE, 30.0),
        Light::point(Vec3::new(-2.5, 5.0, -0.5), Vec3::ONE, 30.0),
    ];
    (s, lights)
}

/// Whether the segment p → light passes through the slab scaled by `k` about its centre.
fn blocked(p: DVec3, light: DVec3, k: f64) -> bool {
    // The slab is 1 x 0.2 x 1: scaling about its centre by k grows each side by (k − 1) · half.
    let (lo, hi) = (DVec3::new(-0.5, 1.4, -0.5), DVec3::new(0.5, 1.6, 0.5));
    let c = (lo + hi) / 2.0;
    segment_hits_box(p, light, c + (lo - c) * k, c + (hi - c) * k, 0.0)
}

#[test]
fn an_occluder_shadows_the_floor_where_each_light_says() {
    let (mut scene, lights) = shadow_scene();
    let mut r = renderer();
    let mut render = |l: Vec<Light>| {
        scene.lights = l;
        r.render(&scene, 0.0).unwrap().luminance
    };
    let la = render(vec![lights[0]]);
    let lb = render(vec![lights[1]]);
    let lab = render(lights.to_vec());
    let (mut umbra, mut lit, mut umbra_a_lit_b) = ([0; 2], [0; 2], 0);
    let eye = scene.camera.eye().as_dvec3();
    for y in 0..scene.render.height {
        for x in 0..scene.render.width {
            let (o, d) = pixel_ray(&scene, x, y);
            let Some(hit) = raycast(&scene, o, d, 1e9) else {
                continue;
            };
            if hit.object != 0 {
                continue; // only floor pixels
            }
            for (k, (l, lum)) in lights.iter().zip([&la, &lb]).enumerate() {
                let lp = l.position.as_dvec3();
                let g = lum.get_pixel(x, y)[0] as f64;
                if blocked(hit.p, lp, 0.75) {
                    assert_eq!(
                        g, 0.0,
                        "light {k}: floor pixel {x},{y} is in the umbra but lit ({g})"
                    );
                    umbra[k] += 1;
                } else if !blocked(hit.p, lp, 1.4) {
                    let surface = lights::Surface {
                        p: hit.p,
                        n: hit.n,
                        albedo: DVec3::splat(0.5),
                        metalness: 0.0,
                        roughness: 0.8,
                    };
                    let cpu = lights::point_light(&surface, eye, lp, DVec3::splat(30.0));
                    assert!(
                        (g - cpu.x).abs() <= 1e-3 * cpu.x + 1e-5,
                        "light {k}: {x},{y} lit: GPU {g} vs CPU {}",
                        cpu.x
                    );
                    lit[k] += 1;
                }
            }
            // With both lights: in A's umbra and B's full light, only B arrives.
            let (pa, pb) = (lights[0].position.as_dvec3(), lights[1].position.as_dvec3());
            if blocked(hit.p, pa, 0.75) && !blocked(hit.p, pb, 1.4) {
                let both = lab.get_pixel(x, y)[0];
                let only_b = lb.get_pixel(x, y)[0];
                assert!(
                    only_b > 0.0 && (both - only_b).abs() <= 1e-6 * only_b,
                    "{x},{y}: {both} vs {only_b}"
                );
                umbra_a_lit_b += 1;
            }
        }
    }
    eprintln!("umbra pixels {umbra:?}, lit pixels {lit:?}, A-umbra lit by B {umbra_a_lit_b}");
    assert!(umbra.iter().all(|&n| n >= 50), "{umbra:?}");
    assert!(lit.iter().all(|&n| n >= 1000), "{lit:?}");
    assert!(umbra_a_lit_b >= 50);
}

/// 8-bit albedo maps are SRGB8 textures: the GPU decodes them. On hardware the decode is the
/// exact curve; llvmpipe samples SRGB8 through an approximation, measured here at up to 2.5%
/// off in the darkest bytes and under 1% from byte 11 up. The tolerance (3%) still tells the
/// sRGB curve from a 2.2 power (off by 6–50% below byte 30), which is checked too.
#[test]
fn srgb_albedo_bytes_decode_by_the_srgb_curve() {
    let dir = tempfile::tempdir().unwrap();
    let mut r = renderer();
    let mut worst = (0.0f64, 0u8);
    let mut power_misses = 0;
    for byte in [
        0u8, 1, 2, 5, 10, 11, 20, 50, 64, 100, 128, 150, 187, 200, 230, 254, 255,
    ] {
        // Three channels with three different bytes.
        let px = [byte, 255 - byte, byte / 2];
        let path = dir.path().join(format!("albedo{byte}.png"));
        image::RgbImage::from_pixel(4, 4, image::Rgb(px))
            .save(&path)
            .unwrap();
        std::fs::write(
            dir.path().join("plane.obj"),
            MeshData::plane(20.0, 20.0, 1.0).to_obj(""),
        )
        .unwrap();
        let toml = format!(
            "[render]\nwidth = 8\nheight = 8\nambient = [1.0, 1.0, 1.0]\n\
             [camera]\norbit = {{ theta = 0.0, phi = 89.0, distance = 3.0 }}\n\
             [[object]]\nmesh = \"plane.obj\"\nalbedo = \"albedo{byte}.png\"\n"
        );
        let scene = Scene::from_toml(&toml, "colour.toml", dir.path()).unwrap();
        let frame = r.render(&scene, 0.0).unwrap();
        for p in frame.luminance.pixels() {
            for c in 0..3 {
                let want = tonemap::srgb_to_linear(px[c] as f64 / 255.0);
                let got = p[c] as f64;
                let tolerance = 0.03 * want + 1e-7;
                assert!(
                    (got - want).abs() <= tolerance,
                    "byte {}: {got} vs {want}",
                    px[c]
                );
                if want > 0.0 && (got - want).abs() / want > worst.0 {
                    worst = ((got - want).abs() / want, px[c]);
                }
                let power = (px[c] as f64 / 255.0).powf(2.2);
                if (power - want).abs() > tolerance {
                    power_misses += 1;
                }
            }
        }
    }
    eprintln!(
        "worst relative error of the decode: {:.4} (byte {})",
        worst.0, worst.1
    );
    assert!(
        power_misses > 0,
        "the tolerance cannot tell sRGB from a 2.2 power"
    );
}

#[test]
fn known_luminance_tone_maps_to_the_expected_byte() {
    let mut r = renderer();
    // No objects: every pixel is the background, whose luminance is the ambient colour.
    let (mut off_by_one, mut checked) = (0, 0);
    let values = [
        0.0f32, 0.5, 1.0, 2.0, 3.7, 5.0, 8.0, 12.0, 20.0, 40.0, 80.0, 1000.0,
    ];
    for gamma in [Gamma::Power(2.2), Gamma::Srgb, Gamma::Power(1.0)] {
        for exposure in [0.1f32, 0.37] {
            for chunk in values.chunks(3) {
                let l = Vec3::new(
                    chunk[0],
                    *chunk.get(1).unwrap_or(&0.0),
                    *chunk.get(2).unwrap_or(&0.0),
                );
                let mut s = empty_scene(4);
                s.render.ambient = l;
                s.render.exposure = exposure;
                s.render.gamma = gamma;
                let frame = r.render(&s, 0.0).unwrap();
                let g = match gamma {
                    Gamma::Power(g) => Some(g as f64),
                    Gamma::Srgb => None,
                };
                let p = frame.image.get_pixel(2, 2).0;
                for c in 0..3 {
                    let want = tonemap::tonemap_byte(l[c] as f64, exposure as f64, g);
                    // The power curve is computed in the shader and rounded by the UNORM8
                    // conversion: exact. The sRGB curve is the render target's: GL lets its
                    // encoder differ from the exact curve, and llvmpipe's does by one step.
                    let slack = if g.is_some() { 0 } else { 1 };
                    assert!(
                        (p[c] as i32 - want as i32).abs() <= slack,
                        "L {} exposure {exposure} {gamma:?}: byte {} vs {want}",
                        l[c],
                        p[c]
                    );
                    off_by_one += (p[c] != want) as u32;
                    checked += 1;
                }
                assert_eq!(p[3], 255);
            }
        }
    }
    eprintln!("{checked} channels checked, {off_by_one} one step from the exact sRGB byte");
    assert!(checked >= 70);
}

#[test]
fn frames_do_not_leak_state_into_each_other() {
    // One renderer: another scene at another size first, then the default scene; a fresh
    // renderer: the default scene alone. The luminance must be identical, bit for bit.
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 96;
    scene.render.height = 64;
    let fresh = renderer().render(&scene, 0.0).unwrap().luminance;
    let mut r = renderer();
    let mut other = floor_and_wall(50);
    other
        .lights
        .push(Light::point(Vec3::new(1.0, 2.0, 1.0), Vec3::ONE, 5.0));
    r.render(&other, 0.0).unwrap();
    r.render(&scene, 0.7).unwrap();
    let again = r.render(&scene, 0.0).unwrap().luminance;
    assert!(
        fresh == again,
        "a frame depends on what was rendered before it"
    );
}

#[test]
fn the_material_layer_variant_gives_the_same_luminance() {
    // Constant materials: albedo through a half-float layer (relative error ≤ 2⁻¹¹).
    let mut s = floor_and_wall(64);
    s.lights.push(Light::point(
        Vec3::new(1.0, 2.5, 1.5),
        Vec3::new(1.0, 0.9, 0.8),
        20.0,
    ));
    s.lights.push(Light::spot(
        Vec3::new(-1.0, 3.0, 1.0),
        Vec3::new(0.5, -1.0, -0.5),
        20.0,
        35.0,
        Vec3::ONE,
        30.0,
    ));
    let mut r = renderer();
    let paper = r.render(&s, 0.0).unwrap().luminance;
    s.render.gbuffer = pbr_gl::scene::GBufferLayout::MaterialLayer;
    let layered = r.render(&s, 0.0).unwrap().luminance;
    for (i, (a, b)) in paper.as_raw().iter().zip(layered.as_raw()).enumerate() {
        if i % 4 != 3 {
            assert!(
                (a - b).abs() <= 1e-3 * a.abs() + 1e-6,
                "component {i}: {a} vs {b}"
            );
        }
    }
    // Textured: the same picture by the golden-image check (mip levels are chosen from the
    // mesh's derivatives instead of the G-buffer's uv, so silhouettes may differ slightly).
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 128;
    scene.render.height = 128;
    let paper = r.render(&scene, 0.0).unwrap().image;
    scene.render.gbuffer = pbr_gl::scene::GBufferLayout::MaterialLayer;
    for mode in [
        pbr_gl::scene::LightingMode::PerLight,
        pbr_gl::scene::LightingMode::SinglePass,
    ] {
        scene.render.lighting = mode;
        let layered = r.render(&scene, 0.0).unwrap().image;
        let (stats, _, mut p) = pbr_gl::compare::flip(&paper, &layered).unwrap();
        eprintln!("material layer, {mode:?}: {stats}");
        assert!(stats.mean <= 0.01 && p(0.99) <= 0.1, "{mode:?}: {stats}");
    }
}

#[test]
fn a_light_at_the_eye_or_on_a_surface_gives_no_nan_and_matches_the_cpu() {
    // pow(1 − v·h, 5) with v·h rounded over 1 gave hundreds of NaN pixels for a light at (or
    // within 1e-2 of) the eye; a light on a surface divided by a zero distance.
    let base = floor_and_wall(96);
    let eye = base.camera.eye();
    for at in [
        eye,
        eye + Vec3::new(0.004, -0.003, 0.002),
        Vec3::new(0.3, 0.0, 0.2),
    ] {
        let mut s = base.clone();
        s.lights = vec![Light {
            shadow: false,
            ..Light::point(at, Vec3::ONE, 20.0)
        }];
        let frame = renderer().render(&s, 0.0).unwrap();
        assert_finite(&format!("light at {at}"), &frame.luminance);
        if at == eye {
            check_against_cpu(&s);
        }
    }
}

#[test]
fn a_mirrored_object_renders_lit_and_shadowed_as_its_mirror_image() {
    // A UV sphere with an even number of segments is its own mirror image in x: scaled by
    // [-1, 1, 1] it must render as the unmirrored one (it rendered inside out: its winding
    // flipped, so the G-buffer flipped its normals and the shadow pass culled its lit faces).
    let render = |scale: Vec3| {
        let mut s = floor_and_wall(96);
        s.objects.push(constant_object(
            "ball",
            MeshData::uv_sphere(0.5, 32, 16),
            [0.7, 0.7, 0.7],
            0.0,
            0.4,
            Transform {
                translate: Vec3::new(0.0, 0.5, 0.0),
                scale,
                ..Transform::default()
            },
        ));
        s.lights
            .push(Light::point(Vec3::new(1.5, 3.0, 2.0), Vec3::ONE, 40.0));
        renderer().render(&s, 0.0).unwrap().luminance
    };
    let plain = render(Vec3::ONE);
    let mirrored = render(Vec3::new(-1.0, 1.0, 1.0));
    let (mut diff, mut total) = (0.0f64, 0.0f64);
    for (a, b) in plain.pixels().zip(mirrored.pixels()) {
        for c in 0..3 {
            diff += (a[c] - b[c]).abs() as f64;
            total += a[c].abs() as f64;
        }
    }
    println!(
        "mirrored vs plain: relative difference {:.2e}",
        diff / total
    );
    assert!(diff / total < 2e-3, "relative difference {}", diff / total);
}

/// Every tone mapper on the GPU against its CPU mirror (src/tonemap.rs), over a luminance
/// ramp from 0.001 to 1000 (the background, whose luminance is the ambient colour), with
/// coloured and grey inputs: within one 8-bit step (f32 on the GPU against f64).
#[test]
fn every_tone_mapper_matches_its_cpu_mirror() {
    use pbr_gl::scene::ToneMapper;
    let mut r = renderer();
    let mut worst = 0;
    for op in ToneMapper::WORDS
        .iter()
        .map(|w| w.parse::<ToneMapper>().unwrap())
    {
        for i in 0..=12 {
            let l = 10f32.powf(-3.0 + 0.5 * i as f32);
            for tint in [Vec3::ONE, Vec3::new(1.0, 0.45, 0.1)] {
                let mut s = empty_scene(4);
                s.render.ambient = l * tint;
                s.render.exposure = 0.8;
                s.render.tonemap = op;
                s.render.white_point = 3.0;
                let frame = r.render(&s, 0.0).unwrap();
                let p = frame.image.get_pixel(2, 2).0;
                let want =
                    pbr_gl::reference::tonemap::bytes(op, (l * tint).as_dvec3(), 0.8, 3.0, 2.2);
                for c in 0..3 {
                    let d = (p[c] as i32 - want[c] as i32).abs();
                    worst = worst.max(d);
                    assert!(
                        d <= 1,
                        "{op} L {}: byte {} vs the CPU's {}",
                        l * tint[c],
                        p[c],
                        want[c]
                    );
                }
            }
        }
    }
    eprintln!("largest difference: {worst} steps");
}

/// The built-in material sweep (`--scene spheres`): metalness grows to the right and
/// roughness downwards, and it shows — a smooth metal's highlights stand far above its mean,
/// the rough dielectric at the bottom left is nearly flat. (Spheres are not
/// checked pixel by pixel against the CPU mirror: its ray caster sees the flat triangles, the
/// GPU the interpolated normals; the flat-surface tests above do that.)
#[test]
fn the_material_sweep_runs_from_dielectric_to_metal_and_smooth_to_rough() {
    use pbr_gl::scene::ScalarMap;
    let mut s = Scene::spheres();
    assert_eq!(s.objects.len(), 49);
    let value = |m: &ScalarMap| match m {
        ScalarMap::Constant(v) => *v,
        ScalarMap::Image(_) => panic!("constant maps"),
    };
    for (i, o) in s.objects.iter().enumerate() {
        let (row, col) = ((i / 7) as f32, (i % 7) as f32);
        assert!((value(&o.material.metalness) - col / 6.0).abs() < 1e-6);
        assert!((value(&o.material.roughness) - row / 6.0).abs() < 1e-6);
    }
    s.render.width = 224;
    s.render.height = 224;
    let frame = renderer().render(&s, 0.0).unwrap();
    // A sphere's highlight contrast: its brightest pixel over its mean (red channel).
    let contrast = |i: usize| {
        let c = s.objects[i].transform.translate.as_dvec3();
        let (mut best, mut sum, mut n) = (0f32, 0f32, 0f32);
        for y in 0..224 {
            for x in 0..224 {
                let (o, d) = pixel_ray(&s, x, y);
                if (o + d * (c - o).dot(d) - c).length() < 0.35 {
                    let v = frame.luminance.get_pixel(x, y)[0];
                    (best, sum, n) = (best.max(v), sum + v, n + 1.0);
                }
            }
        }
        best / (sum / n)
    };
    // Row 1 (roughness 1/6): row 0's mirror-like highlights are smaller than a pixel here.
    let (smooth_metal, rough_dielectric) = (contrast(13), contrast(42));
    eprintln!("highlight contrast: smooth metal {smooth_metal:.2}, rough dielectric {rough_dielectric:.2}");
    assert!(
        smooth_metal > 3.0 * rough_dielectric,
        "{smooth_metal} vs {rough_dielectric}"
    );
}

/// The BRDF term views hold the exact factors the lighting shader computes: on the flat floor
/// and wall, every covered pixel's D, G, F, kD, diffuse, specular and n·l for light 0 against
/// `brdf::terms` on the CPU (from the ray-cast hit), and the unit-range views' bytes are the
/// values themselves.
#[test]
fn brdf_term_views_hold_the_cpu_mirrors_terms() {
    use pbr_gl::render::Inspect;
    let mut s = floor_and_wall(64);
    s.lights.push(Light::point(
        Vec3::new(1.0, 2.5, 1.5),
        Vec3::new(1.0, 0.9, 0.8),
        20.0,
    ));
    let mut r = renderer();
    let gpu = r.renderer().upload(&s).unwrap();
    let view = pbr_gl::View::of(&s, 0.0);
    let eye = s.camera.eye().as_dvec3();
    let light = s.lights[0].position.as_dvec3();
    let names = [
        "brdf-d",
        "brdf-g",
        "brdf-f",
        "brdf-kd",
        "brdf-diffuse",
        "brdf-specular",
        "ndotl",
    ];
    let mut compared = 0;
    for (k, name) in names.iter().enumerate() {
        let shown = r
            .renderer()
            .inspect(&gpu, &view, Inspect::named(name).unwrap())
            .unwrap();
        let buffer = r.renderer().read_luminance(64, 64);
        let (layer_a, _) = r.renderer().read_gbuffer();
        for y in 0..64 {
            for x in 0..64 {
                let (o, d) = pixel_ray(&s, x, y);
                let Some(hit) = raycast(&s, o, d, 1e9) else {
                    continue;
                };
                let g = layer_a.get_pixel(x, y).0;
                if (DVec3::new(g[0] as f64, g[1] as f64, g[2] as f64) - hit.p).length() > 1e-3 {
                    continue; // a silhouette pixel
                }
                let (albedo, metal, rough) = albedo_metal_rough(&s, hit.object);
                let (l, _) = lights::towards(hit.p, light);
                let t = brdf::terms(hit.n, (eye - hit.p).normalize(), l, albedo, metal, rough);
                let want = [
                    DVec3::splat(t.d),
                    DVec3::splat(t.g),
                    t.f,
                    t.k_d,
                    t.diffuse,
                    t.specular,
                    DVec3::splat(t.no_l),
                ][k];
                let p = buffer.get_pixel(x, y).0;
                let got = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                assert!(
                    (got - want).abs().max_element() <= 1e-3 * want.max_element() + 1e-6,
                    "{name} at {x},{y}: GPU {got} vs CPU {want}"
                );
                if matches!(k, 1 | 2 | 3 | 6) {
                    let byte = shown.image.get_pixel(x, y)[0] as f64;
                    assert!(
                        (byte - 255.0 * want.x.clamp(0.0, 1.0)).abs() <= 1.0,
                        "{name} byte at {x},{y}: {byte} vs {}",
                        255.0 * want.x
                    );
                }
                compared += 1;
            }
        }
    }
    assert!(compared > 7 * 1000, "{compared} pixels compared");
}

/// The `ambient` view is the ambient term alone: with no AO, every covered pixel's luminance
/// is `ambient · albedo` (the CPU's), whatever the lights.
#[test]
fn the_ambient_view_is_ambient_times_albedo() {
    let mut s = floor_and_wall(48);
    s.render.ambient = Vec3::new(0.2, 0.3, 0.4);
    s.lights
        .push(Light::point(Vec3::new(1.0, 2.5, 1.5), Vec3::ONE, 20.0));
    let mut r = renderer();
    let gpu = r.renderer().upload(&s).unwrap();
    let view = pbr_gl::View::of(&s, 0.0);
    r.renderer()
        .inspect(
            &gpu,
            &view,
            pbr_gl::render::Inspect::named("ambient").unwrap(),
        )
        .unwrap();
    let lum = r.renderer().read_luminance(48, 48);
    let mut n = 0;
    for y in 0..48 {
        for x in 0..48 {
            let (o, d) = pixel_ray(&s, x, y);
            let Some(hit) = raycast(&s, o, d, 1e9) else {
                continue;
            };
            let (albedo, _, _) = albedo_metal_rough(&s, hit.object);
            let want = s.render.ambient.as_dvec3() * albedo;
            let p = lum.get_pixel(x, y).0;
            let got = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            if (got - want).abs().max_element() < 1e-5 {
                n += 1;
            }
        }
    }
    assert!(n > 1500, "{n} pixels are ambient · albedo");
}

/// `phong = { … }` in a scene file: read into the material, each key optional; a typo and an
/// absurd or negative shininess are errors with the line.
#[test]
fn phong_parameters_are_read_from_the_scene_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("tri.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n",
    )
    .unwrap();
    let base = dir.path().to_str().unwrap();
    let toml =
        "[[object]]\nmesh = \"tri.obj\"\nphong = { diffuse = [0.2, 0.4, 0.6], shininess = 40 }\n";
    let s = Scene::from_toml(toml, "p.toml", base).unwrap();
    let p = s.objects[0].material.phong;
    assert_eq!(p.diffuse, Some([0.2, 0.4, 0.6]));
    assert_eq!(p.specular, None);
    assert_eq!(p.shininess, Some(40.0));
    for (bad, says) in [
        ("phong = { shinyness = 4 }\n", "shinyness"),
        ("phong = { shininess = 1e9 }\n", "at most 1e6"),
        ("phong = { shininess = -1 }\n", "shininess"),
    ] {
        let toml = format!("[[object]]\nmesh = \"tri.obj\"\n{bad}");
        let e = Scene::from_toml(&toml, "p.toml", base)
            .unwrap_err()
            .to_string();
        assert!(e.contains("p.toml:3") && e.contains(says), "{bad}: {e}");
    }
}
