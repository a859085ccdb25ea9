//! Light from an environment, against independent CPU evaluations: the white furnace (a
//! uniform environment of radiance 1, no lights) on a metal and a white dielectric sphere,
//! every covered pixel against the directional albedo of the paper's BRDF at that pixel's n·v,
//! integrated on the CPU by `brdf::directional_albedo`; with energy compensation, against 1;
//! specular occlusion against its formula; the GPU's precomputation against its CPU mirror;
//! a sphere in the generated studio against a brute-force CPU integration of the paper's BRDF
//! over the same map.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use pbr_gl::reference::brdf;
use pbr_gl::reference::environment::{frame, precompute, prefilter_at};
use pbr_gl::render::ssao::SsaoSettings;
use pbr_gl::scene::environment::{
    uv_to_direction, EnvBackground, EnvImage, EnvSource, Environment,
};
use pbr_gl::scene::{MeshData, Transform};

fn furnace(metal: f32, roughness: f32) -> pbr_gl::Scene {
    let mut s = empty_scene(96);
    s.camera.distance = 4.0;
    s.objects.push(constant_object(
        "sphere",
        MeshData::uv_sphere(1.0, 96, 48),
        [1.0; 3],
        metal,
        roughness,
        Transform::default(),
    ));
    s.environment = Some(Environment::new(EnvSource::Uniform([1.0; 3])));
    s.render.ambient = Vec3::ZERO;
    s
}

/// (worst relative error, mean relative error, pixels) of the sphere's luminance against the
/// CPU's directional albedo at each pixel's n·v (n·v ≥ 0.2: the table's grazing end is coarse).
fn compare(metal: f32, roughness: f32) -> (f64, f64, usize) {
    let s = furnace(metal, roughness);
    // The CPU's albedo by n·v, tabulated (it depends on nothing else here).
    let table: Vec<f64> = (0..=40)
        .map(|i| {
            let nov = 0.2 + 0.8 * i as f64 / 40.0;
            let v = DVec3::new((1.0 - nov * nov).max(0.0).sqrt(), 0.0, nov);
            brdf::directional_albedo(v, DVec3::ONE, metal as f64, roughness as f64, 64).x
        })
        .collect();
    let (mut worst, mut sum, mut n) = (0f64, 0f64, 0usize);
    for (normal, v, luminance) in sphere_pixels(&s, 0.2) {
        let nov = normal.dot(v);
        let t = (nov - 0.2) / 0.8 * 40.0;
        let i = (t.floor() as usize).min(39);
        let want = table[i] + (table[i + 1] - table[i]) * (t - i as f64);
        let got = luminance.y;
        let e = (got - want).abs() / want;
        worst = worst.max(e);
        sum += e;
        n += 1;
    }
    assert!(n > 1000, "{n} pixels");
    (worst, sum / n as f64, n)
}

#[test]
fn a_metal_sphere_in_the_white_furnace_shows_the_brdfs_directional_albedo() {
    // Measured: mean 0.17%, 0.19%, 0.15% (the table's last row is roughness 1 itself).
    for (roughness, bound) in [(0.2, 0.01), (0.5, 0.01), (1.0, 0.01)] {
        let (worst, mean, n) = compare(1.0, roughness);
        eprintln!("metal, roughness {roughness}: mean relative error {mean:.4}, worst {worst:.4} over {n} pixels");
        assert!(
            mean < bound && worst < 0.06,
            "metal r {roughness}: mean {mean}, worst {worst}"
        );
    }
}

/// A white dielectric: the CPU's total is the paper's BRDF (diffuse weighted per direction by
/// 1 − F(v·h)); the environment pass weights its diffuse by 1 − (F0·A + B), the split sum's
/// average — the one place the two differ, measured here.
#[test]
fn a_white_dielectric_in_the_white_furnace_is_close_to_the_brdfs_total() {
    for roughness in [0.2, 0.5, 1.0] {
        let (worst, mean, n) = compare(0.0, roughness);
        eprintln!("dielectric, roughness {roughness}: mean relative error {mean:.4}, worst {worst:.4} over {n} pixels");
        assert!(mean < 0.05, "dielectric r {roughness}: mean {mean}");
    }
}

/// Bad environment maps are errors naming the file (and the scene line), never a panic.
#[test]
fn bad_environment_maps_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let wide = dir.path().join("square.exr");
    image::Rgb32FImage::from_pixel(8, 8, image::Rgb([1.0, 1.0, 1.0]))
        .save(&wide)
        .unwrap();
    let png = dir.path().join("map.png");
    image::RgbImage::from_pixel(8, 4, image::Rgb([1, 2, 3]))
        .save(&png)
        .unwrap();
    let cut = dir.path().join("cut.hdr");
    std::fs::write(
        &cut,
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 8\n\x02\x02",
    )
    .unwrap();
    // A header declaring 200000 x 100000 texels (80 GB as floats) in a file of a few bytes.
    let huge = dir.path().join("huge.hdr");
    std::fs::write(
        &huge,
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 200000\n\x02\x02",
    )
    .unwrap();
    let bright = dir.path().join("bright.exr");
    let mut img = image::Rgb32FImage::from_pixel(8, 4, image::Rgb([1.0, 1.0, 1.0]));
    img.put_pixel(5, 2, image::Rgb([1e13, 1.0, 1.0]));
    img.save(&bright).unwrap();
    for (file, says) in [
        (bright.clone(), "at pixel (5, 2), past the 1e12"),
        (huge.clone(), "at most 8192 wide"),
        (wide.clone(), "twice as wide"),
        (png.clone(), "not a Radiance .hdr or OpenEXR"),
        (cut.clone(), "cannot be decoded"),
        (dir.path().join("missing.hdr"), "missing.hdr"),
    ] {
        let toml = format!("[environment]\nmap = {:?}\n", file.display().to_string());
        let e = pbr_gl::Scene::from_toml(&toml, "env.toml", ".")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("env.toml:2") && e.contains(says),
            "{}: {e}",
            file.display()
        );
    }
    // An intensity that would overflow the frame's floats.
    let e = pbr_gl::Scene::from_toml(
        "[environment]\ngenerated = \"studio\"\nintensity = 1e6\n",
        "env.toml",
        ".",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("env.toml:") && e.contains("`intensity` 1000000 is past 1e4"),
        "{e}"
    );
    // Typos and out-of-range values, each on the line that has them.
    for (toml, line, says) in [
        ("generated = \"studoi\"\n", 2, "studio"),
        ("generated = \"sky\"\nturbidity = 11\n", 3, "2..=10"),
        (
            "generated = \"sky\"\nbackground = \"blurry\"\n",
            3,
            "\"blur\"",
        ),
    ] {
        let e = pbr_gl::Scene::from_toml(&format!("[environment]\n{toml}"), "env.toml", ".")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("env.toml:{line}")) && e.contains(says),
            "{toml}: {e}"
        );
    }
}

/// A mirror-like metal sphere (roughness 0.05) in a dark environment with one small bright
/// patch shows the patch where the reflection direction, computed on the CPU from the
/// G-buffer's normal and the eye, points at it; rotated by 90°, the environment moves it to
/// where the CPU says.
#[test]
fn a_bright_patch_is_reflected_where_the_cpu_says_and_follows_the_rotation() {
    use pbr_gl::scene::environment::into_environment;
    let patch = DVec3::new(0.6, 0.5, 0.62).normalize();
    let map = EnvImage::from_fn("patch", 512, |d| {
        if d.dot(patch) > 6f64.to_radians().cos() {
            DVec3::splat(50.0)
        } else {
            DVec3::splat(0.01)
        }
    });
    for rotation in [0.0f32, 90.0] {
        let mut s = furnace(1.0, 0.05);
        s.render.width = 128;
        s.render.height = 128;
        s.camera.theta_deg = 60.0;
        s.camera.phi_deg = 20.0;
        s.environment = Some(Environment {
            rotation_deg: rotation,
            background: EnvBackground::Ambient,
            ..Environment::new(EnvSource::Map(map.clone()))
        });
        let mut r = renderer();
        let frame = r.render(&s, 0.0).unwrap();
        let (a, b) = r.renderer().read_gbuffer();
        let eye = s.camera.eye().as_dvec3();
        let (mut best, mut at) = (0f32, (0, 0));
        for (x, y, p) in frame.luminance.enumerate_pixels() {
            if a.get_pixel(x, y)[3].abs() + b.get_pixel(x, y)[0].abs() + b.get_pixel(x, y)[1].abs()
                > 0.5
                && p[1] > best
            {
                (best, at) = (p[1], (x, y));
            }
        }
        let (pa, pb) = (a.get_pixel(at.0, at.1), b.get_pixel(at.0, at.1));
        let n = DVec3::new(pa[3] as f64, pb[0] as f64, pb[1] as f64).normalize();
        let p = DVec3::new(pa[0] as f64, pa[1] as f64, pa[2] as f64);
        let v = (eye - p).normalize();
        let reflected = 2.0 * n.dot(v) * n - v;
        // What the environment shows in that world direction, in its own frame.
        let seen = into_environment(reflected, rotation as f64);
        let angle = seen.dot(patch).clamp(-1.0, 1.0).acos().to_degrees();
        eprintln!("rotation {rotation}°: brightest pixel {at:?} ({best}), its reflection {angle:.1}° from the patch");
        assert!(best > 5.0, "the patch is reflected: {best}");
        assert!(
            angle < 8.0,
            "rotation {rotation}: the reflection points {angle:.1}° from the patch"
        );
    }
}

/// With energy compensation (Fdez-Agüera 2019) a white furnace loses nothing: a metal of
/// albedo 1 and a white dielectric show radiance 1 at every n·v, where the paper's single
/// scattering loses up to a fifth of it at roughness 1.
#[test]
fn energy_compensation_closes_the_white_furnace() {
    for metal in [1.0, 0.0] {
        for roughness in [0.2, 0.5, 1.0] {
            let mean_error = |compensate: bool| {
                let mut s = furnace(metal, roughness);
                s.environment.as_mut().unwrap().energy_compensation = compensate;
                let px = sphere_pixels(&s, 0.2);
                assert!(px.len() > 1000);
                px.iter().map(|(_, _, l)| (l.y - 1.0).abs()).sum::<f64>() / px.len() as f64
            };
            let (off, on) = (mean_error(false), mean_error(true));
            eprintln!(
                "metalness {metal}, roughness {roughness}: mean |L − 1| {off:.4} single scattering, {on:.4} compensated"
            );
            assert!(on < 0.01, "compensated: {on}");
            if metal == 1.0 && roughness == 1.0 {
                assert!(
                    off > 0.1,
                    "the paper's BRDF loses energy at roughness 1: {off}"
                );
            }
        }
    }
}

/// Specular occlusion: with an AO map of 0.5 on a smooth metal, the environment's light is
/// the AO's 0.5 times the unoccluded light, or with `specular_occlusion` Lagarde's
/// clamp((n·v + ao)^(2^(−16 r − 1)) − 1 + ao) times it, pixel by pixel.
#[test]
fn specular_occlusion_follows_lagardes_formula() {
    let roughness = 0.1f64;
    let light = |occlusion: f32, so: bool| {
        let mut s = furnace(1.0, roughness as f32);
        s.objects[0].material.occlusion = pbr_gl::scene::ScalarMap::Constant(occlusion);
        s.environment.as_mut().unwrap().specular_occlusion = so;
        sphere_pixels(&s, 0.2)
    };
    let open = light(1.0, false);
    let (plain, occluded) = (light(0.5, false), light(0.5, true));
    assert_eq!(open.len(), occluded.len());
    let (mut worst_ao, mut worst_so, mut mean_ratio) = (0f64, 0f64, 0f64);
    for ((a, b), c) in open.iter().zip(&plain).zip(&occluded) {
        let nov = a.0.dot(a.1);
        let so = ((nov + 0.5).powf((-16.0 * roughness - 1.0).exp2()) - 1.0 + 0.5).clamp(0.0, 1.0);
        worst_ao = worst_ao.max((b.2.y / a.2.y - 0.5).abs() / 0.5);
        worst_so = worst_so.max((c.2.y / a.2.y - so).abs() / so);
        mean_ratio += c.2.y / b.2.y / open.len() as f64;
    }
    eprintln!("ao 0.5: worst {worst_ao:.4}; specular occlusion: worst {worst_so:.4}, on average {mean_ratio:.3}x the ao's");
    assert!(worst_ao < 0.01 && worst_so < 0.01, "{worst_ao} {worst_so}");
    assert!(
        mean_ratio > 1.03,
        "specular occlusion changes a smooth metal: {mean_ratio}"
    );
}

/// The prefiltered levels and the split-sum table drawn on the GPU against the CPU mirror's
/// (the same samples in f64), and the irradiance map uploaded: the studio, and a map whose
/// width is no power of two.
#[test]
fn the_gpu_precomputation_matches_its_cpu_mirror() {
    let odd = EnvImage::from_fn("odd", 300, |d| {
        DVec3::new(
            0.2 + d.x.max(0.0) * 3.0,
            0.5 + d.y * 0.4,
            1.0 + (d.z * 9.0).sin(),
        )
    });
    for source in [EnvSource::Studio, EnvSource::Map(odd)] {
        let mut s = furnace(1.0, 0.5);
        s.environment = Some(Environment::new(source.clone()));
        let mut r = renderer();
        let gpu = r.renderer().upload(&s).unwrap();
        let env = gpu.environment.as_ref().unwrap();
        let cpu = precompute(s.environment.as_ref().unwrap());
        assert_eq!(env.levels() as usize, cpu.prefiltered.len());
        let irradiance = env.read_irradiance().unwrap();
        let levels = cpu.prefiltered.iter().enumerate().map(|(i, l)| {
            (
                format!("level {i}"),
                env.read_prefiltered(i as u32).unwrap(),
                l,
            )
        });
        let all = levels.chain(std::iter::once((
            "irradiance".to_string(),
            irradiance,
            &cpu.inputs.irradiance,
        )));
        for (what, got, want) in all {
            assert_eq!(got.len(), want.texels.len());
            let (mut worst, mut sum) = (0f64, 0f64);
            for (g, w) in got.iter().zip(&want.texels) {
                for c in 0..3 {
                    let e = (g[c] - w[c]).abs() as f64 / (w[c] as f64).max(0.05);
                    worst = worst.max(e);
                    sum += e;
                }
            }
            let mean = sum / (3 * got.len()) as f64;
            eprintln!(
                "{}: {what}: mean relative difference {mean:.5}, worst {worst:.4}",
                want.name.display()
            );
            assert!(mean < 0.002 && worst < 0.02, "{what}: {mean} {worst}");
        }
        let lut = env.read_lut().unwrap();
        let worst = lut
            .iter()
            .zip(&cpu.lut)
            .map(|(g, w)| (g[0] - w[0]).abs().max((g[1] - w[1]).abs()))
            .fold(0f32, f32::max);
        eprintln!("split-sum table: worst difference {worst:.2e}");
        assert!(worst < 1e-3, "{worst}");
    }
}

/// The paper's BRDF over `map` at (n, v), brute force on the CPU: the diffuse lobe summed over
/// every texel of a 256 x 128 copy (each its solid angle), the specular lobe by 4096
/// GGX-distributed half vectors (a Hammersley set rotated per pixel) against the full map.
fn brute_force(
    map: &EnvImage,
    quad: &EnvImage,
    n: DVec3,
    v: DVec3,
    albedo: DVec3,
    metal: f64,
    r: f64,
) -> DVec3 {
    brute_force_n(map, quad, n, v, albedo, metal, r, 16384)
}

#[allow(clippy::too_many_arguments)]
fn brute_force_n(
    map: &EnvImage,
    quad: &EnvImage,
    n: DVec3,
    v: DVec3,
    albedo: DVec3,
    metal: f64,
    r: f64,
    count: u32,
) -> DVec3 {
    let mut diffuse = DVec3::ZERO;
    let (w, h) = (quad.width as usize, quad.height as usize);
    for y in 0..h {
        let theta = (y as f64 + 0.5) / h as f64 * std::f64::consts::PI;
        let d_omega = (2.0 * std::f64::consts::PI / w as f64)
            * (std::f64::consts::PI / h as f64)
            * theta.sin();
        for x in 0..w {
            let l = uv_to_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
            let nol = n.dot(l);
            if nol <= 0.0 {
                continue;
            }
            let t = quad.texels[y * w + x];
            let radiance = DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64);
            diffuse += brdf::terms(n, v, l, albedo, metal, r).diffuse * radiance * nol * d_omega;
        }
    }
    let rr = r.clamp(brdf::MIN_ROUGHNESS, 1.0);
    let a2 = rr.powi(4);
    let (t, b) = frame(n);
    let shift = (n.x * 12.9898 + n.y * 78.233 + n.z * 37.719)
        .sin()
        .abs()
        .fract();
    let mut specular = DVec3::ZERO;
    for i in 0..count {
        let u1 = (i as f64 + 0.5) / count as f64;
        let u2 = ((i.reverse_bits() as f64) / 4294967296.0 + shift).fract();
        let phi = 2.0 * std::f64::consts::PI * u1;
        let cos_t = ((1.0 - u2) / (1.0 + (a2 - 1.0) * u2)).sqrt();
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let hh = t * (sin_t * phi.cos()) + b * (sin_t * phi.sin()) + n * cos_t;
        let l = 2.0 * v.dot(hh) * hh - v;
        let (nol, voh) = (n.dot(l), v.dot(hh));
        if nol <= 0.0 || voh <= 0.0 {
            continue;
        }
        // pdf(l) = D(n·h) n·h / (4 v·h).
        let pdf = brdf::d_ggx(cos_t, rr) * cos_t / (4.0 * voh);
        let f = brdf::terms(n, v, l, albedo, metal, r).specular;
        specular += f * map.sample(l) * nol / pdf;
    }
    diffuse + specular / count as f64
}

/// A smooth generated environment: a sky-blue to ground-brown gradient and a broad warm lobe
/// (cos⁴ around a direction up and to the right, peak 6).
fn smooth_environment() -> EnvImage {
    let lobe = DVec3::new(0.5, 0.6, 0.3).normalize();
    EnvImage::from_fn("smooth", 512, move |d| {
        let sky = DVec3::new(0.35, 0.5, 0.8).lerp(DVec3::new(0.3, 0.22, 0.15), (1.0 - d.y) / 2.0);
        sky + DVec3::new(6.0, 4.5, 3.0) * d.dot(lobe).max(0.0).powi(4)
    })
}

/// (mean, worst) relative error of the RGB sums of a sphere (metalness `metal`, `roughness`)
/// lit by `map` alone against [`brute_force`], over every 7th covered pixel with n·v ≥ 0.2.
fn against_brute_force(map: &EnvImage, metal: f64, roughness: f64) -> (f64, f64) {
    let quad = map.downsampled(256);
    let albedo = DVec3::new(0.95, 0.64, 0.54);
    let mut s = furnace(metal as f32, roughness as f32);
    s.objects[0].material.albedo = pbr_gl::scene::ColorMap::Constant(albedo.as_vec3().to_array());
    s.camera.theta_deg = 30.0;
    s.camera.phi_deg = 15.0;
    s.environment = Some(Environment::new(EnvSource::Map(map.clone())));
    let px = sphere_pixels(&s, 0.2);
    let (mut sum, mut worst, mut count) = (0f64, 0f64, 0usize);
    for (n, v, got) in px.iter().step_by(7) {
        let want = brute_force(map, &quad, *n, *v, albedo, metal, roughness);
        let e = ((got.x + got.y + got.z) - (want.x + want.y + want.z)).abs()
            / (want.x + want.y + want.z);
        sum += e;
        worst = worst.max(e);
        count += 1;
    }
    assert!(count > 300, "{count} pixels");
    (sum / count as f64, worst)
}

/// A sphere in a smooth generated environment against the brute-force integral of the
/// paper's BRDF over the same map: roughness 0.2, 0.5, 1.0, metal and dielectric, within 3%
/// except the metal at roughness 0.5. Measured mean errors: metal 0.95%, 10.2%, 0.3%;
/// dielectric 1.1%, 0.7%, 2.6%. The metal at 0.5 is the split sum's own error: its n = v = r
/// lobe is not the oblique lobe a sphere shows at mid roughness (the best lean of the lookup
/// towards the normal measured, 0.7–0.8, gives 9.7%: `the_prefilters_choices_measured`),
/// docs/frame.md.
#[test]
fn a_sphere_in_a_smooth_environment_matches_a_brute_force_integration() {
    let bounds = [
        (1.0, 0.2, 0.03),
        (1.0, 0.5, 0.13),
        (1.0, 1.0, 0.03),
        (0.0, 0.2, 0.03),
        (0.0, 0.5, 0.03),
        (0.0, 1.0, 0.03),
    ];
    within_bounds("smooth", &smooth_environment(), &bounds);
}

/// Each (metalness, roughness, bound) of a sphere lit by `map` against the brute force; the
/// mean relative errors are printed, and every one over its bound is reported.
fn within_bounds(name: &str, map: &EnvImage, bounds: &[(f64, f64, f64)]) {
    let mut failed = Vec::new();
    for &(metal, roughness, bound) in bounds {
        let (mean, worst) = against_brute_force(map, metal, roughness);
        eprintln!("{name}: metalness {metal}, roughness {roughness}: mean relative error {mean:.4}, worst {worst:.4}");
        if mean >= bound {
            failed.push(format!("metal {metal} r {roughness}: {mean}"));
        }
    }
    assert!(failed.is_empty(), "{name}: {failed:?}");
}

/// The same in the generated studio, whose soft boxes are the split sum's hard case (a lobe
/// that straddles a panel's edge, or the horizon, is not a lobe around r). The bounds are the
/// measured errors with a margin: they guard against getting worse, and docs/frame.md states
/// them.
#[test]
fn a_sphere_in_the_studio_is_near_a_brute_force_integration() {
    let bounds = [
        (1.0, 0.2, 0.10),
        (1.0, 0.5, 0.18),
        (1.0, 1.0, 0.04),
        (0.0, 0.2, 0.06),
        (0.0, 0.5, 0.06),
        (0.0, 1.0, 0.06),
    ];
    within_bounds("studio", &EnvSource::Studio.image(1024), &bounds);
}

/// The default scene (normal-mapped, grazing floor) under the sky with every option on, SSAO
/// included: every pixel finite; the background is the map, or with `background = "blur"` its
/// level at roughness 0.4, where the CPU says.
#[test]
fn every_option_at_once_stays_finite_and_the_backgrounds_are_where_the_cpu_says() {
    let toml = "[environment]\ngenerated = \"sky\"\nspecular_occlusion = true\n\
                energy_compensation = true\nkeep_ambient = true\n[render]\nssao = true\n\
                width = 128\nheight = 128\n[camera]\neye = [0.0, 0.4, 4.0]\n\
                target = [0.0, 1.2, 0.0]\n";
    let mut scene = pbr_gl::Scene::default_scene().unwrap();
    let extra = pbr_gl::Scene::from_toml(toml, "all.toml", ".").unwrap();
    scene.environment = extra.environment.clone();
    *scene.render.pass_mut::<SsaoSettings>() = extra.render.pass::<SsaoSettings>();
    scene.render.width = 128;
    scene.render.height = 128;
    scene.camera = extra.camera;
    let mut r = renderer();
    let sharp = r.render(&scene, 0.0).unwrap().luminance;
    assert_finite("every option", &sharp);
    scene.environment.as_mut().unwrap().background = EnvBackground::Blur;
    let blurred = r.render(&scene, 0.0).unwrap().luminance;
    assert_finite("blurred background", &blurred);
    // The top rows are sky: each pixel the map there (sharp), or the CPU's prefiltered level
    // at roughness 0.4 there (blurred; both bilinear between texel centres, as the GPU reads).
    let env = scene.environment.as_ref().unwrap();
    let maps = precompute(env);
    let mut worst = (0f64, 0f64);
    for x in (0..128).step_by(9) {
        let (_, d) = pixel_ray(&scene, x, 3);
        let want_blur = maps.prefiltered_at(d, 0.4).y;
        let want_map = maps.inputs.chain[0].sample(d).y;
        let (b, m) = (
            blurred.get_pixel(x, 3)[1] as f64,
            sharp.get_pixel(x, 3)[1] as f64,
        );
        worst.0 = worst.0.max((b - want_blur).abs() / want_blur);
        worst.1 = worst.1.max((m - want_map).abs() / want_map);
    }
    eprintln!(
        "background against the CPU: blurred {:.4}, sharp {:.4} (worst relative)",
        worst.0, worst.1
    );
    assert!(worst.0 < 0.02 && worst.1 < 0.02, "{worst:?}");
}

/// The measurements behind the prefilter's choices (docs/frame.md), on the CPU; slow, so run
/// on demand: `cargo test --release --test environment -- --ignored --nocapture`.
/// Prints the filtered importance sampling's error by sample count and lod bias against 4096
/// samples without filtering (the studio's chain), and for a metal sphere in the smooth map
/// the split sum's mean error against the brute force with the lookup leaned towards the
/// normal by factors 0.5–1 (1: the mirror direction; Lagarde's factor is what the shader uses).
#[test]
#[ignore]
fn the_prefilters_choices_measured() {
    use pbr_gl::reference::environment::split_sum;
    use pbr_gl::scene::environment::{mip_chain, source_level};
    let chain = mip_chain(source_level(&EnvSource::Studio.image(1024)));
    let dirs: Vec<DVec3> = (0..400)
        .map(|i| uv_to_direction((i as f64 * 0.618034).fract(), (i as f64 + 0.5) / 400.0))
        .collect();
    for alpha in [1.0 / 16.0, 0.25, 1.0] {
        let reference: Vec<DVec3> = dirs
            .iter()
            .map(|d| prefilter_at(&chain, *d, alpha, 4096, -20.0))
            .collect();
        for (n, bias) in [
            (64, 0.0),
            (64, 1.0),
            (256, 0.0),
            (256, 0.5),
            (1024, 0.0),
            (1024, 0.5),
        ] {
            let mean = dirs
                .iter()
                .zip(&reference)
                .map(|(d, want)| {
                    ((prefilter_at(&chain, *d, alpha, n, bias).y - want.y) / want.y).abs()
                })
                .sum::<f64>()
                / dirs.len() as f64;
            eprintln!(
                "prefilter at alpha {alpha}: {n} samples, lod bias {bias}: mean error {mean:.4}"
            );
        }
    }
    let map = smooth_environment();
    let chain = mip_chain(source_level(&map));
    let small = map.downsampled(256);
    let albedo = DVec3::new(0.95, 0.64, 0.54);
    let sum = |x: DVec3| x.x + x.y + x.z;
    for r in [0.5f64, 1.0] {
        let mut s = furnace(1.0, r as f32);
        s.objects[0].material.albedo =
            pbr_gl::scene::ColorMap::Constant(albedo.as_vec3().to_array());
        (s.camera.theta_deg, s.camera.phi_deg) = (30.0, 15.0);
        let px = sphere_pixels(&s, 0.2);
        let factors = [1.0, 0.9, 0.8, 0.7, 0.6, 0.5];
        let mut leaned = vec![0.0; factors.len()];
        let mut count = 0.0;
        for (n, v, _) in px.iter().step_by(29) {
            let nov = n.dot(*v);
            let (a, b) = split_sum(nov, r, 2048);
            let s_f = albedo * a + DVec3::splat(b);
            let want = sum(brute_force(&map, &small, *n, *v, albedo, 1.0, r));
            let mirror = (2.0 * nov * *n - *v).normalize();
            for (k, f) in factors.iter().enumerate() {
                let d = n.lerp(mirror, *f).normalize();
                leaned[k] +=
                    (sum(prefilter_at(&chain, d, r * r, 256, 1.0) * s_f) - want).abs() / want;
            }
            count += 1.0;
        }
        for (k, f) in factors.iter().enumerate() {
            eprintln!(
                "metal, roughness {r}: lean factor {f}: {:.4}",
                leaned[k] / count
            );
        }
    }
}
