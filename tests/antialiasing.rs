//! Antialiasing (`[render] aa`): on a high-contrast silhouette the edge pixels come closer to
//! their exact coverage (computed on the CPU) with FXAA and closer still with supersampling;
//! SSAA4 is within a small FLIP distance of SSAA8; FXAA blurs sharp interior texture detail
//! only a little.

mod common;

use common::*;
use glam::Vec3;
use pbr_gl::scene::{Antialiasing, ColorMap, ImageData, MeshData, Pixels, Transform};
use pbr_gl::{Light, Scene};

/// A white square turned 17° about the view axis, on black, seen from above, its lit face
/// tone-mapped to pure white, no gamma.
fn silhouette(aa: Antialiasing) -> Scene {
    let mut s = empty_scene(160);
    s.camera.theta_deg = 90.0;
    s.camera.phi_deg = 90.0;
    s.camera.distance = 6.0;
    s.render.tonemap = pbr_gl::scene::ToneMapper::Linear;
    s.render.exposure = 50.0;
    // Gamma 1: a byte is the fraction of light, comparable with the coverage.
    s.render.gamma = pbr_gl::scene::Gamma::Power(1.0);
    s.render.aa = aa;
    s.objects.push(constant_object(
        "square",
        MeshData::plane(2.0, 2.0, 1.0),
        [1.0; 3],
        0.0,
        1.0,
        Transform {
            rotate_deg: Vec3::new(0.0, 17.0, 0.0),
            ..Transform::default()
        },
    ));
    s.lights
        .push(Light::directional(Vec3::NEG_Y, Vec3::ONE, 1.0));
    s
}

/// Each pixel's exact coverage by the square, from 16 x 16 rays per pixel against the plane,
/// computed here on the CPU.
fn coverage(scene: &Scene) -> Vec<f64> {
    let (w, h) = (scene.render.width, scene.render.height);
    let (sin, cos) = 17f64.to_radians().sin_cos();
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let mut inside = 0;
            for j in 0..16 {
                for i in 0..16 {
                    let (fx, fy) = (
                        x as f64 + (i as f64 + 0.5) / 16.0,
                        y as f64 + (j as f64 + 0.5) / 16.0,
                    );
                    let (o, d) = subpixel_ray(scene, fx, fy);
                    let p = o + d * (-o.y / d.y);
                    // Into the square's frame: undo its rotation about Y.
                    let (u, v) = (cos * p.x - sin * p.z, sin * p.x + cos * p.z);
                    inside += (u.abs() <= 1.0 && v.abs() <= 1.0) as u32;
                }
            }
            out.push(inside as f64 / 256.0);
        }
    }
    out
}

/// Mean |pixel − exact coverage| over the edge pixels (coverage strictly between 0 and 1).
fn edge_error(img: &image::RgbaImage, coverage: &[f64]) -> f64 {
    let (mut sum, mut n) = (0.0, 0.0);
    for (p, &c) in img.pixels().zip(coverage) {
        if c > 0.0 && c < 1.0 {
            sum += (p[1] as f64 / 255.0 - c).abs();
            n += 1.0;
        }
    }
    assert!(n > 100.0, "{n} edge pixels");
    sum / n
}

/// The silhouette's edge pixels against their exact coverage: without antialiasing a pixel is
/// all in or all out (error about 1/4); FXAA's blend brings it closer, supersampling closer
/// still (SSAA4 within 0.02 on average: 16 samples and the 8-bit step).
/// The largest difference in steps between `a` and `b` where the square covers a whole pixel.
fn inside_step(a: &image::RgbaImage, b: &image::RgbaImage, coverage: &[f64]) -> u8 {
    a.pixels()
        .zip(b.pixels())
        .zip(coverage)
        .filter(|(_, &c)| c == 1.0)
        .flat_map(|((p, q), _)| p.0.into_iter().zip(q.0).map(|(x, y)| x.abs_diff(y)))
        .max()
        .unwrap()
}

#[test]
fn edge_pixels_approach_their_exact_coverage_with_fxaa_and_more_with_supersampling() {
    let mut r = renderer();
    let exact = coverage(&silhouette(Antialiasing::None));
    let mut error = |aa| edge_error(&r.render(&silhouette(aa), 0.0).unwrap().image, &exact);
    let (none, fxaa, ssaa2, ssaa4) = (
        error(Antialiasing::None),
        error(Antialiasing::Fxaa),
        error(Antialiasing::Ssaa2),
        error(Antialiasing::Ssaa4),
    );
    eprintln!("edge pixels, mean |value − coverage|: none {none:.4}, fxaa {fxaa:.4}, ssaa2 {ssaa2:.4}, ssaa4 {ssaa4:.4}");
    assert!(none > 0.15, "no AA: all or nothing: {none}");
    assert!(fxaa < 0.8 * none, "FXAA: {fxaa} vs none {none}");
    // Measured: none 0.21, FXAA 0.068, SSAA2 0.065, SSAA4 0.019.
    assert!(
        ssaa2 < 0.5 * none && ssaa4 < 0.5 * ssaa2,
        "SSAA: 2 {ssaa2}, 4 {ssaa4}"
    );
    assert!(ssaa4 < 0.5 * fxaa, "SSAA4 {ssaa4} beats FXAA {fxaa}");
}

/// `s`'s 8-bit image through `r`, and whether its frame was drawn forward.
fn image(r: &mut pbr_gl::Renderer, s: &Scene) -> (image::RgbaImage, bool) {
    let gpu = r.upload(s).unwrap();
    let img = r.render_image(&gpu, &pbr_gl::View::of(s, 0.0)).unwrap();
    (img, r.last_frame_forward())
}

/// MSAA 4 × in a frame drawn forward (the silhouette's: one light, fused): its edge pixels
/// come about as close to their exact coverage as SSAA 2 × 2's (four samples a pixel too), while
/// inside the square it is the frame without antialiasing within a step (one shaded sample a
/// pixel, resolved through half floats; with the sRGB curve through 8-bit samples, none's
/// bytes). In a frame that is not drawn forward (three lights) it is SSAA 2 × 2, byte for byte.
#[test]
fn msaa4_covers_forward_frames_edges_and_is_ssaa2_elsewhere() {
    let mut hr = renderer();
    let r = hr.renderer();
    let exact = coverage(&silhouette(Antialiasing::None));
    let (none, _) = image(r, &silhouette(Antialiasing::None));
    let (msaa, forward) = image(r, &silhouette(Antialiasing::Msaa4));
    assert!(forward, "the silhouette's frame is drawn forward");
    let (ssaa2, _) = image(r, &silhouette(Antialiasing::Ssaa2));
    let (e_none, e_msaa, e_ssaa2) = (
        edge_error(&none, &exact),
        edge_error(&msaa, &exact),
        edge_error(&ssaa2, &exact),
    );
    eprintln!("edge pixels, mean |value − coverage|: none {e_none:.4}, msaa4 {e_msaa:.4}, ssaa2 {e_ssaa2:.4}");
    // Measured: none 0.212, msaa4 0.084 (the device's four sample positions), ssaa2 0.065.
    assert!(
        e_msaa < 0.5 * e_none && e_msaa < 1.5 * e_ssaa2,
        "msaa4 {e_msaa}, none {e_none}, ssaa2 {e_ssaa2}"
    );
    let inside = inside_step(&none, &msaa, &exact);
    assert!(
        inside <= 1,
        "inside the square msaa4 and none differ by {inside} steps"
    );

    // With the sRGB curve the samples are the 8-bit image itself, averaged in linear by the
    // resolve: decoded, the edges are as close to their coverage; inside, none's bytes.
    let srgb = |aa| {
        let mut s = silhouette(aa);
        s.render.gamma = pbr_gl::scene::Gamma::Srgb;
        s
    };
    let (none_srgb, _) = image(r, &srgb(Antialiasing::None));
    let (msaa_srgb, _) = image(r, &srgb(Antialiasing::Msaa4));
    let decode = |c: u8| pbr_gl::color::srgb_to_linear(c as f64 / 255.0);
    let linear = image::RgbaImage::from_fn(160, 160, |x, y| {
        let p = msaa_srgb.get_pixel(x, y).0;
        let v = |i: usize| (decode(p[i]) * 255.0).round() as u8;
        image::Rgba([v(0), v(1), v(2), 255])
    });
    let e_srgb = edge_error(&linear, &exact);
    assert!(
        e_srgb < 0.5 * e_none && e_srgb < 1.5 * e_ssaa2,
        "msaa4, srgb: {e_srgb}"
    );
    let inside_srgb = inside_step(&none_srgb, &msaa_srgb, &exact);
    assert!(
        inside_srgb == 0,
        "inside the square, msaa4 with the sRGB curve differs from none's by {inside_srgb} steps"
    );

    // Past FORWARD_LIGHTS lights the frame is not forward, and msaa4 is ssaa2.
    let mut three = silhouette(Antialiasing::Msaa4);
    for x in [0.3, -0.3] {
        three
            .lights
            .push(Light::directional(Vec3::new(x, -1.0, 0.0), Vec3::ONE, 0.5));
    }
    assert!(three.lights.len() > pbr_gl::render::FORWARD_LIGHTS);
    let (msaa, forward) = image(r, &three);
    assert!(!forward);
    three.render.aa = Antialiasing::Ssaa2;
    let (ssaa2, _) = image(r, &three);
    assert!(msaa == ssaa2, "three lights: msaa4 is ssaa2");
}

/// MSAA 4 × over an environment's own background (the viewer look's frame), which the resolve
/// draws into the samples no object covered: with the sharp map and the blurred one, behind
/// the silhouette with the sRGB curve, away from the square the background of the frame
/// without antialiasing (within a step), inside the square its bytes, and on the edges each
/// pixel close to its coverage's mix of the white square and the background (computed here
/// from the coverage, as the others), as close as the flat background's edges come.
#[test]
fn msaa4_resolves_an_environments_background_into_its_edges() {
    use pbr_gl::scene::environment::{EnvBackground, EnvSource, Environment};
    let mut hr = renderer();
    let r = hr.renderer();
    let exact = coverage(&silhouette(Antialiasing::None));
    let decode = |c: u8| pbr_gl::color::srgb_to_linear(c as f64 / 255.0);
    for background in [EnvBackground::Map, EnvBackground::Blur] {
        let scene = |aa| {
            let mut s = silhouette(aa);
            s.render.gamma = pbr_gl::scene::Gamma::Srgb;
            // 0.01 x the exposure of 50: the background half of white; the square stays white.
            s.environment = Some(Environment {
                background,
                ..Environment::new(EnvSource::Uniform([0.01; 3]))
            });
            s
        };
        let (none, _) = image(r, &scene(Antialiasing::None));
        let (msaa, forward) = image(r, &scene(Antialiasing::Msaa4));
        assert!(forward, "{background:?}: the frame is drawn forward");
        let bg = decode(none.get_pixel(0, 0)[1]);
        assert!((bg - 0.5).abs() < 0.02, "{background:?}: background {bg}");
        let (mut sum_none, mut sum_msaa, mut n) = (0.0, 0.0, 0.0);
        for ((p, q), &c) in none.pixels().zip(msaa.pixels()).zip(&exact) {
            let step =
                p.0.iter()
                    .zip(q.0)
                    .map(|(a, b)| a.abs_diff(b))
                    .max()
                    .unwrap();
            if c == 0.0 || c == 1.0 {
                assert!(
                    step <= 1,
                    "{background:?}: coverage {c}: {p:?} against {q:?}"
                );
            } else {
                let want = c + (1.0 - c) * bg;
                sum_none += (decode(p[1]) - want).abs();
                sum_msaa += (decode(q[1]) - want).abs();
                n += 1.0;
            }
        }
        let (e_none, e_msaa) = (sum_none / n, sum_msaa / n);
        eprintln!(
            "{background:?}: edge pixels, mean |value − mix|: none {e_none:.4}, msaa4 {e_msaa:.4}"
        );
        assert!(
            n > 100.0 && e_msaa < 0.5 * e_none,
            "{background:?}: msaa4 {e_msaa}, none {e_none} over {n} edge pixels"
        );
    }
}

/// The blurred background of a multisampled frame is drawn at a lower resolution where its
/// blur spans many pixels (`background_upsampling`: 4 × 4 pixels a texel for this 320² view)
/// and read back bilinearly by the resolve: against the frame without antialiasing, which
/// computes it at every pixel, away from the square at most one step anywhere and on fewer
/// than 1% of the channels (a texel misplaced by half a pixel would move many more), and the
/// square itself within a step.
#[test]
fn msaa4s_blurred_background_drawn_coarser_is_the_exact_one_within_a_step() {
    use pbr_gl::render::shared::{background_upsampling, view_rays};
    use pbr_gl::scene::environment::{EnvBackground, EnvSource, Environment, BLUR_ROUGHNESS};
    let mut hr = renderer();
    let r = hr.renderer();
    let scene = |aa| {
        let mut s = silhouette(aa);
        (s.render.width, s.render.height) = (320, 320);
        s.render.gamma = pbr_gl::scene::Gamma::Srgb;
        s.render.tonemap = pbr_gl::scene::ToneMapper::PbrNeutral;
        s.render.exposure = 1.0;
        s.environment = Some(Environment {
            background: EnvBackground::Blur,
            ..Environment::new(EnvSource::Room)
        });
        s
    };
    let s = scene(Antialiasing::Msaa4);
    let camera = pbr_gl::View::of(&s, 0.0).camera;
    let rays = view_rays(&(camera.projection(1.0) * camera.view()));
    assert_eq!(background_upsampling(BLUR_ROUGHNESS, &rays, (320, 320)), 4);
    let exact = coverage(&s);
    let (none, _) = image(r, &scene(Antialiasing::None));
    let (msaa, forward) = image(r, &s);
    assert!(forward, "the frame is drawn forward");
    let (mut apart, mut channels) = (0, 0);
    for ((p, q), &c) in none.pixels().zip(msaa.pixels()).zip(&exact) {
        if c == 0.0 || c == 1.0 {
            for (a, b) in p.0.iter().zip(q.0).take(3) {
                assert!(a.abs_diff(b) <= 1, "coverage {c}: {p:?} against {q:?}");
                apart += usize::from(*a != b && c == 0.0);
                channels += usize::from(c == 0.0);
            }
        }
    }
    eprintln!("background channels a step apart: {apart} of {channels}");
    assert!(
        channels > 150_000 && apart * 100 < channels,
        "{apart} of {channels}"
    );
}

#[test]
fn ssaa4_is_close_to_ssaa8() {
    let mut r = renderer();
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 160;
    scene.render.height = 160;
    let mut image = |aa| {
        scene.render.aa = aa;
        r.render(&scene, 0.0).unwrap().image
    };
    let (none, ssaa4, ssaa8) = (
        image(Antialiasing::None),
        image(Antialiasing::Ssaa4),
        image(Antialiasing::Ssaa8),
    );
    let (near, _, _) = pbr_gl::compare::flip(&ssaa8, &ssaa4).unwrap();
    let (far, _, _) = pbr_gl::compare::flip(&ssaa8, &none).unwrap();
    eprintln!("against SSAA8: SSAA4 {near}\n              none  {far}");
    assert!(
        near.mean < 0.02 && near.mean < far.mean / 2.0,
        "SSAA4 vs SSAA8: {near}; none: {far}"
    );
}

/// A screen-filling quad with an 8-texel checker magnified to 4 pixels a square: FXAA must
/// keep it (mean change under 3% of full scale), since its edges are texture, not geometry.
#[test]
fn fxaa_keeps_sharp_interior_texture_detail() {
    let mut s = empty_scene(128);
    s.camera.theta_deg = 90.0;
    s.camera.phi_deg = 90.0;
    s.camera.distance = 3.0;
    s.render.ambient = Vec3::ONE;
    s.render.tonemap = pbr_gl::scene::ToneMapper::Linear;
    s.render.exposure = 1.0;
    let side = 32u32;
    let pixels: Vec<u8> = (0..side * side)
        .flat_map(|i| {
            let (x, y) = (i % side, i / side);
            let v = if (x / 2 + y / 2) % 2 == 0 { 230 } else { 20 };
            [v, v, v]
        })
        .collect();
    let mut o = constant_object(
        "checker",
        MeshData::plane(4.0, 4.0, 1.0),
        [1.0; 3],
        0.0,
        1.0,
        Transform::default(),
    );
    o.material.albedo = ColorMap::Image(ImageData {
        name: "checker".into(),
        width: side,
        height: side,
        pixels: std::sync::Arc::new(Pixels::Rgb8(pixels)),
        sampling: pbr_gl::scene::Sampling::default(),
    });
    s.objects.push(o);
    let mut r = renderer();
    let plain = r.render(&s, 0.0).unwrap().image;
    s.render.aa = Antialiasing::Fxaa;
    let fxaa = r.render(&s, 0.0).unwrap().image;
    let diff: f64 = plain
        .pixels()
        .zip(fxaa.pixels())
        .map(|(a, b)| (a[1] as f64 - b[1] as f64).abs() / 255.0)
        .sum::<f64>()
        / (128.0 * 128.0);
    let contrast = plain.pixels().map(|p| p[1]).max().unwrap() as i32
        - plain.pixels().map(|p| p[1]).min().unwrap() as i32;
    eprintln!("FXAA on texture detail: mean change {diff:.4} of full scale (contrast {contrast})");
    assert!(contrast > 150, "the checker shows: contrast {contrast}");
    assert!(diff < 0.03, "FXAA blurs the texture: mean change {diff:.4}");
}

/// The figures docs/frame.md gives for choosing the viewer look's antialiasing: every Khronos
/// sample model in the shared assets as a glTF file alone renders it (the viewer look), 256²,
/// each mode against SSAA8 by FLIP, and the frame's cost (median of 5, the upload excluded).
/// A measurement, not a check (timings belong to commands that print them):
/// `cargo test --release --test antialiasing -- --ignored --nocapture`.
#[test]
#[ignore]
fn antialiasing_on_the_gltf_path_quality_and_cost() {
    let Some(shared) = shared_assets("antialiasing_on_the_gltf_path_quality_and_cost") else {
        return;
    };
    let mut r = renderer();
    let modes = [
        Antialiasing::None,
        Antialiasing::Fxaa,
        Antialiasing::Msaa4,
        Antialiasing::Ssaa2,
        Antialiasing::Ssaa4,
    ];
    println!(
        "| model | none | fxaa | msaa4 | ssaa2 | ssaa4 | ms: none | fxaa | msaa4 | ssaa2 | ssaa4 |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let (mut flips, mut times) = ([0.0f64; 5], [0.0f64; 5]);
    let files = KHRONOS_MODELS;
    for file in files {
        let mut scene = Scene::from_gltf(shared.join("khronos-gltf").join(file), None).unwrap();
        let aspect = scene.render.width as f32 / scene.render.height as f32;
        scene.render.height = 256;
        scene.render.width = (256.0 * aspect).round() as u32;
        let mut frame = |aa: Antialiasing| {
            let mut s = scene.clone();
            s.render.aa = aa;
            let gpu = r.renderer().upload(&s).unwrap();
            let view = pbr_gl::View::of(&s, 0.0);
            let mut ms = Vec::new();
            let mut image = None;
            for _ in 0..5 {
                let t = std::time::Instant::now();
                image = Some(r.renderer().render_image(&gpu, &view).unwrap());
                ms.push(t.elapsed().as_secs_f64() * 1e3);
            }
            ms.sort_by(f64::total_cmp);
            (image.unwrap(), ms[2])
        };
        let (reference, _) = frame(Antialiasing::Ssaa8);
        let mut row = (Vec::new(), Vec::new());
        for (i, aa) in modes.iter().enumerate() {
            let (img, ms) = frame(*aa);
            let (stats, _, _) = pbr_gl::compare::flip(&reference, &img).unwrap();
            flips[i] += stats.mean as f64 / files.len() as f64;
            times[i] += ms / files.len() as f64;
            row.0.push(format!("{:.4}", stats.mean));
            row.1.push(format!("{ms:.1}"));
        }
        let name = file.split('/').next().unwrap();
        println!("| {name} | {} | {} |", row.0.join(" | "), row.1.join(" | "));
    }
    println!(
        "| mean | {} | {} |",
        flips.map(|f| format!("{f:.4}")).join(" | "),
        times.map(|t| format!("{t:.1}")).join(" | ")
    );
}
