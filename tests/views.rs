//! The teaching views: each renders, each differs from the others, and several show what they
//! must (the floor's normal is +Y, the copper is metal, the legend is there).

mod common;

use pbr_gl::render::Inspect;
use pbr_gl::{Scene, View};

fn mean_abs_diff(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let sum: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| (*x as i64 - *y as i64).unsigned_abs())
        .sum();
    sum as f64 / a.as_raw().len() as f64
}

#[test]
fn every_view_renders_and_differs_from_the_others() {
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 96;
    scene.render.height = 96;
    // Every pass that has a switch on, for its views (the ao view, the bloom view …).
    for s in pbr_gl::scene::declared::all().iter().filter(|s| s.switch) {
        s.set(
            &mut scene.render,
            pbr_gl::scene::declared::Given::Word("true"),
        )
        .unwrap();
    }
    // For the environment's views (kept with the ambient term, so that the ambient view, the
    // environment's light alone and the final image all differ).
    scene.environment = Some(pbr_gl::scene::environment::Environment {
        keep_ambient: true,
        ..pbr_gl::scene::environment::Environment::new(
            pbr_gl::scene::environment::EnvSource::Studio,
        )
    });
    let mut r = common::renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let view = View::of(&scene, 0.0);
    // Every view, and the shadow and light views of a second light too.
    let mut views = Inspect::all();
    let named = |n: &str| Inspect::named(n).unwrap();
    views.extend([named("shadow").of_light(1), named("light").of_light(1)]);
    let images: Vec<_> = views
        .iter()
        .map(|v| r.renderer().inspect(&gpu, &view, *v).unwrap().image)
        .collect();
    for i in 0..views.len() {
        for j in i + 1..views.len() {
            let d = mean_abs_diff(&images[i], &images[j]);
            assert!(
                d > 2.0,
                "{:?} and {:?} look the same (mean difference {d:.2})",
                views[i],
                views[j]
            );
        }
    }
    // The floor, at the bottom centre: its normal is +Y → (128, 255, 128) give or take the map.
    let n = images[2].get_pixel(48, 90).0;
    assert!(
        n[1] > 240 && (n[0] as i32 - 128).abs() < 30 && (n[2] as i32 - 128).abs() < 30,
        "{n:?}"
    );
    // Metalness: the floor is dielectric (black), the copper sphere metal (white).
    assert_eq!(images[5].get_pixel(48, 90).0[0], 0);
    let copper = scene
        .objects
        .iter()
        .position(|o| o.name == "copper")
        .unwrap();
    let c = scene.objects[copper].transform.translate;
    let aspect = 1.0;
    let clip = scene.camera.projection(aspect) * scene.camera.view() * c.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    let (px, py) = (
        ((ndc.x * 0.5 + 0.5) * 96.0) as u32,
        ((0.5 - ndc.y * 0.5) * 96.0) as u32,
    );
    assert_eq!(images[5].get_pixel(px, py).0[0], 255, "copper at {px},{py}");
    // Background of the G-buffer views is black.
    assert_eq!(images[1].get_pixel(2, 2).0, [0, 0, 0, 255]);
    // The false-colour view has its legend: the bottom rows run from blue-ish to red-ish.
    let lum = views.iter().position(|v| *v == named("luminance")).unwrap();
    let left = images[lum].get_pixel(1, 95).0;
    let right = images[lum].get_pixel(94, 95).0;
    assert!(
        left[2] > left[0] && right[0] > right[2],
        "{left:?} {right:?}"
    );
}

#[test]
fn a_missing_light_is_an_error() {
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 16;
    scene.render.height = 16;
    let mut r = common::renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let view = View::of(&scene, 0.0);
    let e = r
        .renderer()
        .inspect(&gpu, &view, Inspect::named("shadow").unwrap().of_light(7))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("light 7 does not exist"), "{e}");
}

#[test]
fn shaders_reload_and_a_broken_one_keeps_the_last_good() {
    use pbr_gl::render::Shaders;
    let dir = tempfile::tempdir().unwrap();
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    for name in Shaders::builtin().names() {
        std::fs::copy(src.join(name), dir.path().join(name)).unwrap();
    }
    // The files on disk are the ones built in.
    assert!(Shaders::load_dir(dir.path()).unwrap() == Shaders::builtin());
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 16;
    scene.render.height = 16;
    let mut r = common::renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let view = View::of(&scene, 0.0);
    // A tone mapper that paints everything pure red.
    let path = dir.path().join("tonemap.frag");
    let original = std::fs::read_to_string(&path).unwrap();
    let red = original.replace(
        "o_color = vec4(gamma_encoded(c), 1.0);",
        "o_color = vec4(1.0, 0.0, 0.0, 1.0);",
    );
    assert_ne!(red, original);
    std::fs::write(&path, &red).unwrap();
    r.renderer()
        .reload_shaders(&Shaders::load_dir(dir.path()).unwrap())
        .unwrap();
    let img = r.renderer().render(&gpu, &view).unwrap().image;
    assert!(img.pixels().all(|p| p.0 == [255, 0, 0, 255]));
    // A syntax error: reported with the file and its line, and the red program stays.
    let broken = red.replace("void main() {", "void main() {\n    this is not GLSL;");
    std::fs::write(&path, broken).unwrap();
    let e = r
        .renderer()
        .reload_shaders(&Shaders::load_dir(dir.path()).unwrap())
        .unwrap_err()
        .to_string();
    let line = red
        .lines()
        .position(|l| l.starts_with("void main()"))
        .unwrap()
        + 2;
    assert!(e.contains(&format!("tonemap.frag:{line}:")), "{e}");
    let img = r.renderer().render(&gpu, &view).unwrap().image;
    assert!(img.pixels().all(|p| p.0 == [255, 0, 0, 255]));
    std::fs::write(&path, &original).unwrap();

    // Line numbers stay true in a file compiled with #defines (ssao.frag: STAGE) after an
    // #include, and inside a file included by an included file (gbuffer.glsl's material.glsl).
    let break_after = |file: &str, marker: &str| -> usize {
        let path = dir.path().join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        let at = text.lines().position(|l| l.starts_with(marker)).unwrap();
        let mut lines: Vec<&str> = text.lines().collect();
        lines.insert(at + 1, "    this is not GLSL;");
        std::fs::write(&path, lines.join("\n")).unwrap();
        at + 2
    };
    for (file, marker) in [
        ("ssao.frag", "float noise_angle(ivec2 q) {"),
        (
            "material.glsl",
            "vec4 sample_material(sampler2D map, vec2 uv, vec2 dx, vec2 dy) {",
        ),
    ] {
        let original = std::fs::read_to_string(dir.path().join(file)).unwrap();
        let line = break_after(file, marker);
        let e = r
            .renderer()
            .reload_shaders(&Shaders::load_dir(dir.path()).unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("{file}:{line}:")), "{file}:{line}: {e}");
        std::fs::write(dir.path().join(file), original).unwrap();
    }
}

#[test]
fn the_luminance_view_shows_non_finite_pixels_as_such() {
    // A NaN albedo (possible only from code: scene files refuse it) makes NaN luminance; the
    // view marks those pixels magenta and scales the rest as before (it turned the whole frame
    // one colour).
    use pbr_gl::scene::{ColorMap, MeshData, Transform};
    let mut scene = common::empty_scene(64);
    scene.render.ambient = glam::Vec3::splat(0.3);
    let mut bad = common::constant_object(
        "bad",
        MeshData::uv_sphere(0.5, 24, 12),
        [0.5; 3],
        0.0,
        0.5,
        Transform {
            translate: glam::Vec3::new(-0.8, 0.0, 0.0),
            ..Transform::default()
        },
    );
    bad.material.albedo = ColorMap::Constant([f32::NAN, 0.5, 0.5]);
    let good = common::constant_object(
        "good",
        MeshData::uv_sphere(0.5, 24, 12),
        [0.5; 3],
        0.0,
        0.5,
        Transform {
            translate: glam::Vec3::new(0.8, 0.0, 0.0),
            ..Transform::default()
        },
    );
    scene.objects = vec![bad, good];
    scene.camera.distance = 5.0;
    scene.lights.push(pbr_gl::Light::point(
        glam::Vec3::new(0.0, 2.0, 3.0),
        glam::Vec3::ONE,
        20.0,
    ));
    let mut r = common::renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let shown = r
        .renderer()
        .inspect(
            &gpu,
            &View::of(&scene, 0.0),
            Inspect::named("luminance").unwrap(),
        )
        .unwrap()
        .image;
    let magenta = shown.pixels().filter(|p| p.0 == [255, 0, 255, 255]).count();
    let coloured = shown
        .pixels()
        .filter(|p| p.0 != [255, 0, 255, 255] && p[1] > 30)
        .count();
    assert!(magenta > 100, "{magenta} magenta pixels");
    assert!(coloured > 100, "{coloured} scaled pixels");
}

/// An object uploaded again with a new material (the viewer panel's live edit) renders as
/// the scene uploaded with that material from the start.
#[test]
fn replacing_an_objects_material_is_the_same_as_uploading_it() {
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 96;
    scene.render.height = 96;
    let mut r = common::renderer();
    let mut gpu = r.renderer().upload(&scene).unwrap();
    let view = View::of(&scene, 0.0);
    let before = r.renderer().render(&gpu, &view).unwrap().image;
    let copper = scene
        .objects
        .iter()
        .position(|o| o.name == "copper")
        .unwrap();
    let mut edited = scene.clone();
    let m = &mut edited.objects[copper].material;
    m.albedo = pbr_gl::scene::ColorMap::Constant([0.1, 0.6, 0.2]);
    m.roughness = pbr_gl::scene::ScalarMap::Constant(0.9);
    let gl = r.renderer().gl().clone();
    gpu.replace_object(&gl, copper, &edited.objects[copper])
        .unwrap();
    let live = r.renderer().render(&gpu, &view).unwrap().image;
    let fresh_gpu = r.renderer().upload(&edited).unwrap();
    let fresh = r.renderer().render(&fresh_gpu, &view).unwrap().image;
    assert_eq!(
        live.as_raw(),
        fresh.as_raw(),
        "the live edit renders as a fresh upload"
    );
    assert!(mean_abs_diff(&before, &live) > 0.5, "and the edit shows");
    assert!(gpu.replace_object(&gl, 99, &edited.objects[0]).is_err());
}
