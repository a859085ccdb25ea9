//! glTF input on the Khronos originals in `../shared/assets/khronos-gltf/` (skipped, saying so,
//! where they are absent), each checked against what the asset's README says or against
//! numbers computed here independently of the renderer.

mod common;

use common::*;
use glam::{DQuat, DVec3};
use pbr_gl::Scene;
use std::path::PathBuf;

fn khronos(test: &str, file: &str) -> Option<PathBuf> {
    shared_assets(test).map(|s| s.join("khronos-gltf").join(file))
}

fn rgb(img: &image::RgbaImage, x: u32, y: u32) -> [f64; 3] {
    let p = img.get_pixel(x, y);
    [p[0], p[1], p[2]].map(|c| c as f64 / 255.0)
}

/// A front view of `file` (a glTF path) with one directional light from the camera's side and
/// some ambient, as a scene file.
fn front_view(file: &std::path::Path, theta: f32, size: u32) -> Scene {
    let toml = format!(
        "[camera]\norbit = {{ theta = {theta}, phi = 0.0 }}\n[render]\nwidth = {size}\nheight = {size}\nambient = [0.3, 0.3, 0.3]\nexposure = 0.5\n\
         [[light]]\nkind = \"directional\"\ndirection = [0.0, -0.3, {}]\nintensity = 3.0\nshadow = false\n\
         [[object]]\ngltf = {:?}\n",
        if theta > 0.0 { -1.0 } else { 1.0 },
        file.display().to_string()
    );
    Scene::from_toml(&toml, "front.toml", ".").unwrap_or_else(|e| panic!("{e}"))
}

/// TextureSettingsTest: in every row, the "Test" cell (x 0.005..0.905 in the model) must look
/// like its "Sample pass" cell (x 2.151..3.051): compared on a 6 x 6 grid of mean colours
/// found through the G-buffer's world positions. With every sampler forced to REPEAT (what a
/// loader ignoring samplers does) the clamp and mirror rows must fail the same comparison.
#[test]
fn texture_settings_test_cells_match_their_samples() {
    let Some(file) = khronos(
        "texture_settings_test_cells_match_their_samples",
        "TextureSettingsTest/TextureSettingsTest.glb",
    ) else {
        return;
    };
    let mut r = renderer();
    // Rows: the model's z range of each test mesh, which the root node turns into world y.
    let rows = [
        ("single-sided", 2.0947, 2.9947),
        ("double-sided", 1.0703, 1.9703),
        ("clamp s", 0.0174, 0.9174),
        ("clamp t", -1.0196, -0.1196),
        ("repeat s", -2.0538, -1.1538),
        ("repeat t", -3.0908, -2.1908),
        ("mirror s", -4.1278, -3.2278),
        ("mirror t", -5.1648, -4.2648),
    ];
    let differences = |scene: &Scene, r: &mut pbr_gl::HeadlessRenderer| {
        let frame = r.render(scene, 0.0).unwrap();
        let (layer_a, _) = r.renderer().read_gbuffer();
        const N: usize = 6;
        rows.map(|(name, y0, y1)| {
            let mut cells = [[[0.0f64; 4]; N * N]; 2];
            for (x, y, p) in layer_a.enumerate_pixels() {
                let (wx, wy, wz) = (p[0] as f64, p[1] as f64, p[2] as f64);
                if wz.abs() > 0.2 || wy < y0 || wy > y1 {
                    continue;
                }
                let (cell, x0) = if (0.005..0.905).contains(&wx) {
                    (0, 0.005)
                } else if (2.151..3.051).contains(&wx) {
                    (1, 2.151)
                } else {
                    continue;
                };
                let i = (((wx - x0) / 0.9 * N as f64) as usize).min(N - 1);
                let j = (((wy - y0) / 0.9 * N as f64) as usize).min(N - 1);
                let c = rgb(&frame.image, x, y);
                let slot = &mut cells[cell][j * N + i];
                for k in 0..3 {
                    slot[k] += c[k];
                }
                slot[3] += 1.0;
            }
            let mean = |s: &[f64; 4]| [s[0] / s[3], s[1] / s[3], s[2] / s[3]];
            let mut diff = 0.0;
            for (t, s) in cells[0].iter().zip(&cells[1]) {
                assert!(
                    t[3] > 0.0 && s[3] > 0.0,
                    "{name}: a grid square has no pixels"
                );
                let (t, s) = (mean(t), mean(s));
                diff += (0..3).map(|k| (t[k] - s[k]).abs()).sum::<f64>() / 3.0;
            }
            (name, diff / (N * N) as f64)
        })
    };
    let scene = front_view(&file, 90.0, 768);
    let good = differences(&scene, &mut r);
    eprintln!("mean difference per grid square, test vs sample: {good:.4?}");
    for (name, d) in good {
        assert!(
            d < 0.04,
            "{name}: the test cell differs from its sample by {d:.4}"
        );
    }
    let mut repeat = scene.clone();
    for o in &mut repeat.objects {
        if let pbr_gl::scene::ColorMap::Image(img) = &mut o.material.albedo {
            img.sampling = pbr_gl::scene::Sampling::default();
        }
    }
    let bad = differences(&repeat, &mut r);
    eprintln!("with every sampler REPEAT: {bad:.4?}");
    let failed: Vec<&str> = bad
        .iter()
        .filter(|(_, d)| *d > 0.06)
        .map(|(n, _)| *n)
        .collect();
    for row in ["clamp s", "clamp t", "mirror s", "mirror t"] {
        assert!(
            failed.contains(&row),
            "ignoring the sampler must fail {row}: {bad:.4?}"
        );
    }
}

/// TextureCoordinateTest: seen from its default side (−Z, "the front of the model faces −Z"),
/// the quad the README calls top left (positions all positive) is on the screen's top left, its
/// texture coordinates are the image's top left (u, v < 0.4 in glTF's v-down convention), and
/// the image's checkered corner is in its top left corner on screen.
#[test]
fn texture_coordinate_test_top_left_is_top_left() {
    let Some(file) = khronos(
        "texture_coordinate_test_top_left_is_top_left",
        "TextureCoordinateTest/TextureCoordinateTest.gltf",
    ) else {
        return;
    };
    let mut r = renderer();
    let scene = front_view(&file, -90.0, 512);
    let frame = r.render(&scene, 0.0).unwrap();
    let (layer_a, layer_b) = r.renderer().read_gbuffer();
    let (w, h) = layer_a.dimensions();
    let (mut n, mut sx, mut sy, mut dark, mut dx, mut dy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (x, y, p) in layer_a.enumerate_pixels() {
        // The top-left quad, not the large back plane (z > 0) or the origin's edges.
        if !(p[0] > 0.02 && p[1] > 0.02 && p[2] < 0.0) {
            continue;
        }
        let uv = layer_b.get_pixel(x, y);
        let (u, v_gltf) = (uv[2], 1.0 - uv[3]);
        assert!(
            (-0.01..0.41).contains(&u) && (-0.01..0.41).contains(&v_gltf),
            "pixel ({x}, {y}) of the top-left quad reads uv ({u}, {v_gltf})"
        );
        n += 1.0;
        sx += x as f64;
        sy += y as f64;
        let c = rgb(&frame.image, x, y);
        if c.iter().sum::<f64>() < 0.25 {
            dark += 1.0;
            dx += x as f64;
            dy += y as f64;
        }
    }
    assert!(n > 500.0, "the top-left quad covers {n} pixels");
    let (cx, cy) = (sx / n, sy / n);
    assert!(
        cx < w as f64 / 2.0 && cy < h as f64 / 2.0,
        "the top-left quad's centre is at pixel ({cx:.0}, {cy:.0}) of {w}x{h}"
    );
    assert!(dark > 50.0, "no checker squares found ({dark} dark pixels)");
    let (kx, ky) = (dx / dark, dy / dark);
    eprintln!("quad centre ({cx:.0}, {cy:.0}), checker centre ({kx:.0}, {ky:.0})");
    assert!(
        kx < cx && ky < cy,
        "the checkered corner ({kx:.0}, {ky:.0}) must be above and left of the quad's centre ({cx:.0}, {cy:.0})"
    );
}

/// Cameras: the square (rotated −45° about X) seen through the file's perspective camera and
/// through its orthographic one covers the pixel box its corners project to, computed here
/// from the file's numbers with the textbook projections.
#[test]
fn gltf_cameras_frame_the_square_where_their_parameters_say() {
    let Some(file) = khronos(
        "gltf_cameras_frame_the_square_where_their_parameters_say",
        "Cameras/Cameras.gltf",
    ) else {
        return;
    };
    let mut r = renderer();
    let rotation = DQuat::from_xyzw(-0.383, 0.0, 0.0, 0.92375).normalize();
    let corners = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
        .map(|[x, y]| rotation * DVec3::new(x, y, 0.0) - DVec3::new(0.5, 0.5, 3.0));
    let (yfov, xmag, ymag) = (0.7f64, 1.0f64, 1.0f64);
    for (camera, project) in [
        (
            0usize,
            Box::new(move |p: DVec3| {
                let f = 1.0 / (yfov / 2.0).tan();
                (f * p.x / -p.z, f * p.y / -p.z)
            }) as Box<dyn Fn(DVec3) -> (f64, f64)>,
        ),
        (1, Box::new(move |p: DVec3| (p.x / xmag, p.y / ymag))),
    ] {
        let mut scene = Scene::from_gltf(&file, Some(camera)).unwrap();
        assert_eq!(
            (scene.render.width, scene.render.height),
            (1024, 1024),
            "aspect 1"
        );
        scene.render.width = 256;
        scene.render.height = 256;
        // One G-buffer texel a pixel (the viewer look supersamples).
        scene.render.aa = pbr_gl::scene::Antialiasing::None;
        let size = 256.0;
        r.render(&scene, 0.0).unwrap();
        let (layer_a, layer_b) = r.renderer().read_gbuffer();
        let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
        for (x, y, a) in layer_a.enumerate_pixels() {
            let b = layer_b.get_pixel(x, y);
            if a[3] * a[3] + b[0] * b[0] + b[1] * b[1] > 0.25 {
                lo = (lo.0.min(x as f64), lo.1.min(y as f64));
                hi = (hi.0.max(x as f64 + 1.0), hi.1.max(y as f64 + 1.0));
            }
        }
        let px: Vec<(f64, f64)> = corners
            .iter()
            .map(|&c| {
                let (nx, ny) = project(c);
                ((nx + 1.0) / 2.0 * size, (1.0 - ny) / 2.0 * size)
            })
            .collect();
        let want_lo = px
            .iter()
            .fold((f64::MAX, f64::MAX), |a, p| (a.0.min(p.0), a.1.min(p.1)));
        let want_hi = px
            .iter()
            .fold((f64::MIN, f64::MIN), |a, p| (a.0.max(p.0), a.1.max(p.1)));
        eprintln!(
            "camera {camera}: covered {lo:?}..{hi:?}, predicted {want_lo:.1?}..{want_hi:.1?}"
        );
        for (got, want) in [
            (lo.0, want_lo.0),
            (lo.1, want_lo.1),
            (hi.0, want_hi.0),
            (hi.1, want_hi.1),
        ] {
            assert!(
                (got - want).abs() <= 1.5,
                "camera {camera}: edge at {got}, predicted {want:.1}"
            );
        }
    }
}

/// Avocado: the glTF original and the OBJ conversion beside it (same geometry, maps halved to
/// 1024²) render alike under the same camera and lights, and nothing is NaN or Inf. Also
/// measures (printed) how far the OBJ render moves towards the glTF one when the OBJ mesh's
/// tangents are MikkTSpace's instead of pbr-gl's own.
#[test]
fn avocado_gltf_and_obj_render_alike() {
    let Some(shared) = shared_assets("avocado_gltf_and_obj_render_alike") else {
        return;
    };
    let obj = shared.join("khronos-avocado");
    let head = "[camera]\norbit = { theta = 60.0, phi = 20.0 }\n[render]\nwidth = 384\nheight = 384\n\
                [lights]\norbit = { count = 5, radius = 0.42, intensity = 0.9, elevation = 30.0, swing = 20.0 }\n[[object]]\n";
    let gltf = format!(
        "{head}gltf = {:?}\n",
        shared
            .join("khronos-gltf/Avocado/Avocado.gltf")
            .display()
            .to_string()
    );
    let mut obj_toml = format!(
        "{head}mesh = {:?}\n",
        obj.join("avocado.obj").display().to_string()
    );
    for (key, file) in [
        ("albedo", "albedo.png"),
        ("normal", "normal.png"),
        ("metalness", "metallic.png"),
        ("roughness", "roughness.png"),
    ] {
        obj_toml += &format!("{key} = {:?}\n", obj.join(file).display().to_string());
    }
    let mut r = renderer();
    let g = r
        .render(&Scene::from_toml(&gltf, "g.toml", ".").unwrap(), 0.0)
        .unwrap();
    let obj_scene = Scene::from_toml(&obj_toml, "o.toml", ".").unwrap();
    let o = r.render(&obj_scene, 0.0).unwrap();
    assert_finite("avocado (glTF)", &g.luminance);
    assert_finite("avocado (OBJ)", &o.luminance);
    let (stats, _, _) = pbr_gl::compare::flip(&g.image, &o.image).unwrap();
    let mut mikk = obj_scene.clone();
    let mut mesh = (*mikk.objects[0].mesh).clone();
    assert!(pbr_gl::scene::gltf::mikktspace(&mut mesh));
    mikk.objects[0].mesh = std::sync::Arc::new(mesh);
    let m = r.render(&mikk, 0.0).unwrap();
    let (mikk_stats, _, _) = pbr_gl::compare::flip(&g.image, &m.image).unwrap();
    eprintln!("glTF vs OBJ: {stats}\nglTF vs OBJ with MikkTSpace tangents: {mikk_stats}");
    assert!(stats.mean < 0.03 && stats.p99 < 0.2, "glTF vs OBJ: {stats}");
}

/// Every Khronos sample model in the shared assets, as a glTF file alone renders it (the
/// viewer look): finite, framed (the model's pixels touch no edge of the image but fill a fair
/// part of it) and lit (the model's mean tone-mapped brightness above a floor, and its
/// brightest pixels not clipped away); the default scene in the viewer look as well.
/// (Acne under a light is tests/acne.rs's.)
#[test]
fn every_sample_model_renders_framed_and_lit_in_the_viewer_look() {
    let Some(shared) =
        shared_assets("every_sample_model_renders_framed_and_lit_in_the_viewer_look")
    else {
        return;
    };
    let mut r = renderer();
    let mut scenes: Vec<(String, Scene)> = KHRONOS_MODELS
        .iter()
        .map(|f| {
            let s = Scene::from_gltf(shared.join("khronos-gltf").join(f), None)
                .unwrap_or_else(|e| panic!("{f}: {e}"));
            (f.to_string(), s)
        })
        .collect();
    scenes.push((
        "the default scene".into(),
        Scene::default_scene_with(Some(pbr_gl::scene::Look::Viewer)).unwrap(),
    ));
    for (name, mut s) in scenes {
        assert!(
            s.environment.is_some(),
            "{name}: the viewer look's environment"
        );
        let aspect = s.render.width as f32 / s.render.height as f32;
        s.render.height = 160;
        s.render.width = (160.0 * aspect).round() as u32;
        // One G-buffer texel a pixel, so that the two can be matched.
        s.render.aa = pbr_gl::scene::Antialiasing::None;
        let frame = r.render(&s, 0.0).unwrap();
        assert_finite(&name, &frame.luminance);
        let (layer_a, layer_b) = r.renderer().read_gbuffer();
        let (w, h) = (layer_a.width(), layer_a.height());
        let (mut lo, mut hi) = ((w, h), (0, 0));
        let (mut covered, mut sum, mut bright) = (0u32, 0.0f64, 0u32);
        for (x, y, a) in layer_a.enumerate_pixels() {
            let b = layer_b.get_pixel(x, y);
            if a[3] == 0.0 && b[0] == 0.0 && b[1] == 0.0 {
                continue;
            }
            // The G-buffer is bottom-up; the image top-down.
            let p = frame.image.get_pixel(x, h - 1 - y);
            let v = (p[0] as f64 + p[1] as f64 + p[2] as f64) / (3.0 * 255.0);
            covered += 1;
            sum += v;
            bright += (v > 0.98) as u32;
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        let share = covered as f64 / (w * h) as f64;
        let mean = sum / covered.max(1) as f64;
        eprintln!(
            "{name}: covers {:.0}% of the image, box x {}..{} y {}..{} of {w}x{h}, mean brightness {mean:.3}, clipped {:.2}%",
            share * 100.0,
            lo.0,
            hi.0,
            lo.1,
            hi.1,
            100.0 * bright as f64 / covered.max(1) as f64
        );
        assert!(
            share > 0.08,
            "{name}: the model fills {:.1}% of the image",
            share * 100.0
        );
        if name != "the default scene" {
            // The default scene's floor reaches past the frame by design.
            assert!(
                lo.0 > 0 && lo.1 > 0 && hi.0 < w - 1 && hi.1 < h - 1,
                "{name}: the model touches the image's edge ({lo:?}..{hi:?} of {w}x{h})"
            );
        }
        assert!(mean > 0.12, "{name}: too dark, mean brightness {mean:.3}");
        // Not blown out (the Cameras model's square has glTF's default material, white metal,
        // which the room shows near white: 42% of its pixels).
        assert!(
            (bright as f64) < 0.5 * covered as f64,
            "{name}: {bright} of {covered} pixels clipped to white"
        );
    }
}
