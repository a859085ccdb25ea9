//! Third-party assets from `../shared/assets/`: each renders with finite luminance, the
//! malformed OBJ files render or fail with a clear error (never a panic), and one real-asset
//! scene is compared with its golden image.

mod common;

use common::*;
use pbr_gl::Scene;
use std::path::Path;

/// A scene file for one asset folder: its mesh, its maps (where present), the original's light
/// rig scaled to the object, and the camera framing it from `theta`.
pub fn asset_scene(dir: &Path, mesh: &str, maps: &[(&str, &str)], size: f32, theta: f32) -> String {
    let mut object = format!(
        "[[object]]\nmesh = {:?}\n",
        dir.join(mesh).display().to_string()
    );
    for (key, file) in maps {
        object += &format!("{key} = {:?}\n", dir.join(file).display().to_string());
    }
    // Lights at 7 object sizes, as the original's rig was for its ~1-unit objects.
    let radius = 7.0 * size;
    let intensity = 250.0 * size * size;
    format!(
        "[camera]\norbit = {{ theta = {theta}, phi = 20.0 }}\n\
         [render]\nwidth = 128\nheight = 128\n\
         [lights]\norbit = {{ count = 5, radius = {radius}, intensity = {intensity}, elevation = 30.0, swing = 20.0 }}\n\
         {object}"
    )
}

fn load(toml: &str) -> Scene {
    Scene::from_toml(toml, "asset.toml", ".").unwrap_or_else(|e| panic!("{e}"))
}

/// The four real assets, as scene-file texts.
pub fn all(shared: &Path) -> Vec<(&'static str, String)> {
    let monkey = shared.join("filament-monkey");
    let avocado = shared.join("khronos-avocado");
    let board = shared.join("khronos-normal-tangent-test");
    let spot = shared.join("keenan-spot");
    let pbr = [
        ("albedo", "albedo.png"),
        ("normal", "normal.png"),
        ("metalness", "metallic.png"),
        ("roughness", "roughness.png"),
    ];
    // The monkey and the board ship ambient-occlusion maps: the fifth map.
    let mut with_ao = pbr.to_vec();
    with_ao.push(("occlusion", "ao.png"));
    vec![
        (
            "filament-monkey",
            asset_scene(&monkey, "monkey.obj", &with_ao, 1.0, 80.0),
        ),
        (
            "khronos-avocado",
            asset_scene(&avocado, "avocado.obj", &pbr, 0.06, 60.0),
        ),
        (
            "khronos-normal-tangent-test",
            asset_scene(&board, "normal_tangent_test.obj", &with_ao, 1.0, 90.0),
        ),
        (
            "keenan-spot",
            asset_scene(
                &spot,
                "spot_triangulated.obj",
                &[("albedo", "spot_texture.png")],
                1.0,
                60.0,
            ),
        ),
        (
            "keenan-spot-quads",
            asset_scene(
                &spot,
                "spot_quadrangulated.obj",
                &[("albedo", "spot_texture.png")],
                1.0,
                60.0,
            ),
        ),
    ]
}

#[test]
fn real_assets_render_with_finite_luminance() {
    let Some(shared) = shared_assets("real_assets_render_with_finite_luminance") else {
        return;
    };
    let mut r = renderer();
    for (name, toml) in all(&shared) {
        let scene = load(&toml);
        let frame = r.render(&scene, 0.0).unwrap();
        assert_finite(name, &frame.luminance);
        // The object is in view: a good share of the pixels are not background.
        let ambient = scene.render.ambient;
        let covered = frame
            .luminance
            .pixels()
            .filter(|p| {
                (p[0] - ambient.x).abs() + (p[1] - ambient.y).abs() + (p[2] - ambient.z).abs()
                    > 1e-4
            })
            .count();
        assert!(
            covered > 128 * 128 / 20,
            "{name}: only {covered} pixels show the object"
        );
        if std::env::var_os("PBR_GL_TEST_OUT").is_some() {
            let out = Path::new(&std::env::var_os("PBR_GL_TEST_OUT").unwrap())
                .join(format!("{name}.png"));
            pbr_gl::output::write_png(&out, &frame.image).unwrap();
        }
    }
}

#[test]
fn the_monkey_matches_its_golden_image() {
    let Some(shared) = shared_assets("the_monkey_matches_its_golden_image") else {
        return;
    };
    let (_, toml) = all(&shared).remove(0);
    let mut scene = load(&toml);
    scene.render.width = 256;
    scene.render.height = 256;
    let frame = renderer().render(&scene, 0.0).unwrap();
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/filament-monkey-256.png");
    let stats = pbr_gl::compare::compare_with_golden(
        &frame.image,
        &golden,
        pbr_gl::compare::DEFAULT_THRESHOLDS,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("filament-monkey: {stats}");
}

#[test]
fn every_malformed_obj_renders_or_fails_clearly() {
    let Some(shared) = shared_assets("every_malformed_obj_renders_or_fails_clearly") else {
        return;
    };
    let mut r = renderer();
    let (mut rendered, mut refused) = (Vec::new(), Vec::new());
    for sub in ["tobj", "assimp"] {
        let mut files: Vec<_> = std::fs::read_dir(shared.join("obj-robustness").join(sub))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "obj"))
            .collect();
        files.sort();
        for path in files {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            let toml = format!(
                "[render]\nwidth = 32\nheight = 32\n[[object]]\nmesh = {:?}\n",
                path.display().to_string()
            );
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                Scene::from_toml(&toml, "robustness.toml", ".").map(|s| r.render(&s, 0.0))
            }));
            match outcome {
                Err(_) => panic!("{name}: panicked"),
                Ok(Ok(Ok(frame))) => {
                    assert_finite(&name, &frame.luminance);
                    rendered.push(name);
                }
                Ok(Ok(Err(e))) => panic!("{name}: loaded but failed to render: {e}"),
                Ok(Err(e)) => {
                    let msg = e.to_string();
                    assert!(
                        msg.contains(&name),
                        "{name}: the error does not name the file: {msg}"
                    );
                    assert!(
                        msg.contains("robustness.toml:"),
                        "{name}: no scene position: {msg}"
                    );
                    assert!(!msg.contains('\n'), "{name}: not one paragraph: {msg}");
                    eprintln!("refused {msg}");
                    refused.push(name);
                }
            }
        }
    }
    eprintln!("rendered {} files: {rendered:?}", rendered.len());
    eprintln!("refused {} files: {refused:?}", refused.len());
    assert!(
        rendered.len() >= 15 && !refused.is_empty(),
        "{rendered:?} / {refused:?}"
    );
}

/// Mean of luminance × sign(dx) and × sign(dy) over the disc of radius 0.07 around (cx, cy) on
/// the board (world units, from the G-buffer): which way a dome is lit.
fn lit_side(frame: &pbr_gl::Frame, layer_a: &image::Rgba32FImage, cx: f32, cy: f32) -> (f64, f64) {
    let (mut gx, mut gy, mut n) = (0.0, 0.0, 0.0);
    for (x, y, p) in layer_a.enumerate_pixels() {
        let (dx, dy) = (p[0] - cx, p[1] - cy);
        if dx * dx + dy * dy < 0.07 * 0.07 && p[2].abs() < 0.2 {
            let l = frame.luminance.get_pixel(x, y)[1] as f64;
            gx += l * dx.signum() as f64;
            gy += l * dy.signum() as f64;
            n += 1.0;
        }
    }
    assert!(n > 100.0, "no pixels at ({cx}, {cy})");
    (gx / n, gy / n)
}

/// The Khronos normal-tangent test board: each left cell is a dome of real geometry, each right
/// cell a flat quad whose normal map draws the same dome, with its UVs rotated and mirrored in
/// every way. Lit from the right, then from the top, every normal-mapped dome must be lit on the
/// same side as its geometric twin — and with the map's green channel flipped (the DirectX
/// convention, i.e. wrong tangent frames) none may pass both.
#[test]
fn normal_mapped_cells_are_lit_like_their_geometric_twins() {
    let Some(shared) = shared_assets("normal_mapped_cells_are_lit_like_their_geometric_twins")
    else {
        return;
    };
    let board = shared.join("khronos-normal-tangent-test");
    board_test(
        &format!(
            "mesh = {:?}",
            board.join("normal_tangent_test.obj").display().to_string()
        ),
        &board.join("normal.png"),
    );
}

/// The same board from the glTF original: its tangent frames are MikkTSpace's (the file has no
/// TANGENT), computed on its own texture coordinates, turned to pbr-gl's v-up convention.
#[test]
fn gltf_normal_mapped_cells_are_lit_like_their_geometric_twins() {
    let Some(shared) = shared_assets("gltf_normal_mapped_cells_are_lit_like_their_geometric_twins")
    else {
        return;
    };
    let board = shared.join("khronos-gltf/NormalTangentTest");
    board_test(
        &format!(
            "gltf = {:?}\nmetalness = 0.0",
            board.join("NormalTangentTest.gltf").display().to_string()
        ),
        &board.join("NormalTangentTest_Normal.png"),
    );
}

/// Renders the board (`object`: the table's mesh or gltf key) lit from the right and from the
/// top, with `normal` and with `normal`'s green channel flipped, and checks every cell.
fn board_test(object: &str, normal: &Path) {
    let dir = tempfile::tempdir().unwrap();
    let flipped = dir.path().join("normal-flipped-green.png");
    let mut map = image::open(normal).unwrap().into_rgb8();
    for p in map.pixels_mut() {
        p[1] = 255 - p[1];
    }
    map.save(&flipped).unwrap();
    let mut r = renderer();
    let mut render = |normal: &Path, light: [f32; 3]| {
        let toml = format!(
            "[camera]\norbit = {{ theta = 90.0, phi = 0.0 }}\n[render]\nwidth = 512\nheight = 512\nambient = [0.0, 0.0, 0.0]\n\
             [[light]]\nkind = \"directional\"\ndirection = {light:?}\nintensity = 3.0\nshadow = false\n\
             [[object]]\n{object}\nalbedo = [0.8, 0.8, 0.8]\nnormal = {:?}\nroughness = 0.8\n",
            normal.display().to_string()
        );
        let scene = Scene::from_toml(&toml, "board.toml", ".").unwrap();
        let frame = r.render(&scene, 0.0).unwrap();
        let (layer_a, _) = r.renderer().read_gbuffer();
        (frame, layer_a)
    };
    let (from_right, from_top) = ([-1.0, -0.15, -0.6], [-0.15, -1.0, -0.6]);
    let good_x = render(normal, from_right);
    let good_y = render(normal, from_top);
    let bad_x = render(&flipped, from_right);
    let bad_y = render(&flipped, from_top);
    let mut caught = 0;
    for cy in [-0.8f32, -0.4, 0.0, 0.4, 0.8] {
        for cx in [-0.96f32, -0.16, 0.64] {
            // The twin is the cell to the right, 0.32 units away.
            let twin = cx + 0.32;
            let geometry = (
                lit_side(&good_x.0, &good_x.1, cx, cy).0,
                lit_side(&good_y.0, &good_y.1, cx, cy).1,
            );
            let mapped = (
                lit_side(&good_x.0, &good_x.1, twin, cy).0,
                lit_side(&good_y.0, &good_y.1, twin, cy).1,
            );
            let wrong = (
                lit_side(&bad_x.0, &bad_x.1, twin, cy).0,
                lit_side(&bad_y.0, &bad_y.1, twin, cy).1,
            );
            eprintln!("({cx}, {cy}): geometry {geometry:.3?}, normal-mapped {mapped:.3?}, green flipped {wrong:.3?}");
            assert!(
                geometry.0 > 0.05 && geometry.1 > 0.05,
                "({cx}, {cy}): geometric dome {geometry:?}"
            );
            assert!(
                mapped.0 > 0.05 && mapped.1 > 0.05,
                "({cx}, {cy}): normal-mapped dome {mapped:?}, its twin {geometry:?}"
            );
            caught += (wrong.0 < 0.05 || wrong.1 < 0.05) as u32;
        }
    }
    assert_eq!(
        caught, 15,
        "the check must catch a flipped green channel in every cell"
    );
}
