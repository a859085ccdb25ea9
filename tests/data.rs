//! The data outputs (`Renderer::render_data`, `render/data.rs`): depth along the view axis,
//! world normals and object ids at each pixel's centre, checked against a CPU ray cast of the
//! same meshes (independent of the rasterizer), and the same whatever the antialiasing.

mod common;

use glam::{DVec3, Vec3};
use pbr_gl::render::View;
use pbr_gl::scene::{Antialiasing, MeshData, Transform};
use pbr_gl::Scene;

/// A floor (a plane at y = 0) and a sphere of radius 0.8 standing on it, seen from above at
/// an angle, 96² (some pixels see the background above the horizon).
fn scene() -> Scene {
    let mut s = common::empty_scene(96);
    s.objects.push(common::constant_object(
        "floor",
        MeshData::plane(6.0, 6.0, 1.0),
        [0.5; 3],
        0.0,
        0.5,
        Transform::default(),
    ));
    s.objects.push(common::constant_object(
        "ball",
        MeshData::uv_sphere(0.8, 48, 24),
        [0.5; 3],
        0.0,
        0.5,
        Transform {
            translate: Vec3::new(0.3, 0.8, -0.2),
            ..Transform::default()
        },
    ));
    s.camera.target = Vec3::new(0.0, 0.5, 0.0);
    s.camera.distance = 5.0;
    s.camera.phi_deg = 20.0;
    s
}

#[test]
fn depth_normals_and_ids_match_a_cpu_ray_cast_at_every_pixel_centre() {
    let scene = scene();
    let data = common::data_of(&scene);
    let (w, h) = (96usize, 96usize);
    assert_eq!((data.width, data.height), (96, 96));
    let view = scene.camera.view().as_dmat4();
    let centre = DVec3::new(0.3, 0.8, -0.2);
    let cast: Vec<Option<common::Hit>> = (0..w * h)
        .map(|i| {
            let (o, d) = common::pixel_ray(&scene, (i % w) as u32, (i / w) as u32);
            common::raycast(&scene, o, d, 1e9)
        })
        .collect();
    let id_of = |hit: &Option<common::Hit>| hit.as_ref().map_or(0, |h| h.object as u32 + 1);
    let (mut compared, mut edges, mut floor, mut ball) = (0, 0, 0, 0);
    for i in 0..w * h {
        let (x, y) = (i % w, i / w);
        let want = id_of(&cast[i]);
        // A pixel whose neighbour the ray cast gives another id is on an edge: the
        // rasterizer's tie-breaking and the ray cast's may differ there by one pixel.
        let on_edge = [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)]
            .iter()
            .any(|(dx, dy)| {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                (0..w as i64).contains(&nx)
                    && (0..h as i64).contains(&ny)
                    && id_of(&cast[ny as usize * w + nx as usize]) != want
            });
        if on_edge {
            edges += 1;
            if data.ids[i] != want {
                continue;
            }
        }
        assert_eq!(data.ids[i], want, "id at ({x}, {y})");
        let Some(hit) = &cast[i] else {
            assert!(data.depth[i].is_infinite() && data.normal[i] == [0.0; 3]);
            compared += 1;
            continue;
        };
        let depth = -view.transform_point3(hit.p).z;
        let got = data.depth[i] as f64;
        assert!(
            (got - depth).abs() < 1e-4 * depth,
            "depth at ({x}, {y}): {got} vs {depth}"
        );
        let n = DVec3::from_array(data.normal[i].map(f64::from));
        if hit.object == 0 {
            assert!((n - DVec3::Y).length() < 1e-4, "floor normal {n}");
            floor += 1;
        } else {
            // The ball's normals are interpolated across its triangles: within 2° of the
            // sphere's.
            let sphere = (hit.p - centre).normalize();
            assert!(
                n.dot(sphere) > 2f64.to_radians().cos(),
                "ball normal {n} vs {sphere}"
            );
            ball += 1;
        }
        compared += 1;
    }
    assert!(floor > 2000 && ball > 500, "floor {floor}, ball {ball}");
    // Every pixel checked, an edge pixel only where it agrees (most do).
    eprintln!(
        "{} of {edges} edge pixels differ from the ray cast",
        w * h - compared
    );
    let disagreed = w * h - compared;
    assert!(
        disagreed <= edges && disagreed < 50,
        "{disagreed} of {edges} edge pixels"
    );
}

#[test]
fn the_data_are_one_sample_per_pixel_whatever_the_antialiasing() {
    let mut scene = scene();
    let mut r = common::renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let plain = r
        .renderer()
        .render_data(&gpu, &View::of(&scene, 0.0))
        .unwrap();
    for aa in [Antialiasing::Ssaa2, Antialiasing::Fxaa] {
        scene.render.aa = aa;
        // A frame drawn in between leaves them as they were.
        r.renderer().render(&gpu, &View::of(&scene, 0.0)).unwrap();
        let data = r
            .renderer()
            .render_data(&gpu, &View::of(&scene, 0.0))
            .unwrap();
        assert!(data == plain, "{aa:?}");
    }
    // Ids are whole objects: no pixel holds anything but 0, 1 or 2.
    assert!(plain.ids.iter().all(|id| *id <= 2));
    assert!(plain.ids.contains(&0) && plain.ids.contains(&1) && plain.ids.contains(&2));
}

#[test]
fn the_command_line_writes_the_same_data_with_the_image_or_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    let run = |extra: &[&std::path::Path]| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_pbr-gl"));
        c.args([
            "render", "--width", "64", "--height", "48", "--aa", "ssaa2", "-o",
        ])
        .arg(p("out.png"))
        .env("RUST_LOG", "off");
        for (flag, path) in ["--depth", "--normals", "--ids"].iter().zip(extra) {
            c.arg(flag).arg(path);
        }
        c.output().unwrap()
    };
    let (d, n, i) = (p("depth.exr"), p("normals.exr"), p("ids.png"));
    let out = run(&[&d, &n, &i]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The library's numbers for the same scene and size.
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 64;
    scene.render.height = 48;
    let mut r = common::renderer();
    let gpu = r.renderer().upload(&scene).unwrap();
    let want = r
        .renderer()
        .render_data(&gpu, &View::of(&scene, 0.0))
        .unwrap();
    let depth = image::open(&d).unwrap().into_rgb32f();
    let normals = image::open(&n).unwrap().into_rgb32f();
    let ids = image::open(&i).unwrap().into_luma16();
    assert_eq!((ids.width(), ids.height()), (64, 48));
    for (k, px) in depth.pixels().enumerate() {
        assert_eq!(px[0], want.depth[k], "depth {k}");
        assert_eq!(
            normals.as_raw()[k * 3..k * 3 + 3],
            want.normal[k],
            "normal {k}"
        );
        assert_eq!(ids.as_raw()[k] as u32, want.ids[k], "id {k}");
    }
    assert!(want.ids.contains(&0) && want.depth.iter().any(|z| z.is_finite()));
    let table: serde_json::Value =
        serde_json::from_slice(&std::fs::read(p("ids.json")).unwrap()).unwrap();
    let objects = table["objects"].as_array().unwrap();
    assert_eq!(objects.len(), scene.objects.len());
    assert_eq!(objects[0]["id"], 1);
    assert_eq!(objects[0]["name"], scene.objects[0].name.as_str());
    // One that cannot be written (its folder is missing): nothing is, the old image stays.
    std::fs::write(p("out.png"), b"previous").unwrap();
    let missing = p("no/such/folder/ids.png");
    let out = run(&[&d, &n, &missing]);
    assert!(!out.status.success());
    assert_eq!(std::fs::read(p("out.png")).unwrap(), b"previous");
}
