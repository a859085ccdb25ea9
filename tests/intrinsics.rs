//! Camera intrinsics (OpenCV's K and camera-to-world pose): a render lines up with the
//! calibration — known 3D points are seen at the pixels K predicts, found from the data
//! outputs' ids, to within half a pixel.

mod common;

use glam::{Mat3, Mat4, Vec3};
use pbr_gl::scene::{Intrinsics, MeshData, Transform};
use pbr_gl::Camera;

#[test]
fn known_points_land_on_the_pixels_the_intrinsics_predict() {
    let (w, h) = (160u32, 120u32);
    // Off-centre principal point, fx ≠ fy.
    let k = Intrinsics {
        fx: 150.0,
        fy: 140.0,
        cx: 70.3,
        cy: 66.8,
        width: w,
        height: h,
    };
    // A camera 4 m back from the origin, turned 20° about y and 10° about x: OpenCV axes
    // (x right, y down, z forward) as the rotation's columns.
    let r = Mat3::from_rotation_y(20f32.to_radians()) * Mat3::from_rotation_x(-10f32.to_radians());
    let forward = r * Vec3::NEG_Z;
    let eye = -4.0 * forward;
    let cv = Mat3::from_cols(r * Vec3::X, r * Vec3::NEG_Y, forward);
    let pose = Mat4::from_cols(
        cv.x_axis.extend(0.0),
        cv.y_axis.extend(0.0),
        cv.z_axis.extend(0.0),
        eye.extend(1.0),
    );
    let mut scene = common::empty_scene(w);
    scene.render.width = w;
    scene.render.height = h;
    scene.camera = Camera::from_intrinsics(k, pose);
    let points = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.8, 0.4, -0.3),
        Vec3::new(-0.9, -0.5, 0.2),
        Vec3::new(0.5, -0.6, 0.6),
        Vec3::new(-0.4, 0.7, -0.8),
    ];
    for (i, p) in points.iter().enumerate() {
        scene.objects.push(common::constant_object(
            &format!("point {i}"),
            MeshData::uv_sphere(0.04, 24, 12),
            [0.5; 3],
            0.0,
            0.5,
            Transform {
                translate: *p,
                ..Transform::default()
            },
        ));
    }
    // The pose and the intrinsics come back out.
    let back = scene.camera.camera_to_world();
    assert!(back.abs_diff_eq(pose, 1e-4), "{back} vs {pose}");
    assert_eq!(scene.camera.intrinsics_for(w, h), k);
    let data = common::data_of(&scene);
    let world_to_camera = pose.inverse();
    for (i, p) in points.iter().enumerate() {
        let c = world_to_camera.transform_point3(*p);
        let (u, v) = (k.fx * c.x / c.z + k.cx, k.fy * c.y / c.z + k.cy);
        let (mut su, mut sv, mut n) = (0.0, 0.0, 0);
        for (j, id) in data.ids.iter().enumerate() {
            if *id == i as u32 + 1 {
                su += (j as u32 % w) as f32;
                sv += (j as u32 / w) as f32;
                n += 1;
            }
        }
        assert!(n >= 4, "point {i} covers {n} pixels");
        let (gu, gv) = (su / n as f32, sv / n as f32);
        eprintln!("point {i}: {n} px, seen ({gu:.2}, {gv:.2}), predicted ({u:.2}, {v:.2})");
        assert!(
            (gu - u).abs() <= 0.5 && (gv - v).abs() <= 0.5,
            "point {i}: seen at ({gu:.2}, {gv:.2}), predicted ({u:.2}, {v:.2})"
        );
        // And the depth there is the point's z in the camera's frame (less the radius).
        let centre = (gv.round() as u32 * w + gu.round() as u32) as usize;
        assert!(
            (data.depth[centre] - (c.z - 0.04)).abs() < 0.01,
            "{}",
            data.depth[centre]
        );
    }
}

#[test]
fn bad_intrinsics_are_refused_by_name() {
    let c = Camera {
        intrinsics: Some(Intrinsics {
            fx: 0.0,
            fy: 100.0,
            cx: 10.0,
            cy: 10.0,
            width: 20,
            height: 20,
        }),
        ..Camera::default()
    };
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("intrinsics") && e.contains("fx"), "{e}");
}

#[test]
fn a_scene_file_gives_the_same_calibrated_camera_and_refuses_a_non_rigid_pose() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("calibrated.toml");
    let write = |pose: &str| {
        std::fs::write(
            &path,
            format!(
                "[render]\nwidth = 160\nheight = 120\n\n[camera]\n\
                 intrinsics = {{ fx = 150.0, fy = 140.0, cx = 70.3, cy = 66.8 }}\n\
                 pose = {pose}\n"
            ),
        )
        .unwrap();
    };
    // 90° about y: OpenCV's z (forward) along world −x, y (down) along world −y, from (3, 1, 0).
    write("[[0, 0, -1, 3], [0, -1, 0, 1], [-1, 0, 0, 0], [0, 0, 0, 1]]");
    let scene = pbr_gl::Scene::load(&path).unwrap();
    let pose = Mat4::from_cols_array_2d(&[
        [0.0, 0.0, -1.0, 0.0],
        [0.0, -1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0, 0.0],
        [3.0, 1.0, 0.0, 1.0],
    ]);
    let k = Intrinsics {
        fx: 150.0,
        fy: 140.0,
        cx: 70.3,
        cy: 66.8,
        width: 160,
        height: 120,
    };
    let want = Camera::from_intrinsics(k, pose);
    assert_eq!(scene.camera.intrinsics, Some(k));
    assert!(scene.camera.view().abs_diff_eq(want.view(), 1e-5));
    assert!(scene.camera.camera_to_world().abs_diff_eq(pose, 1e-4));
    // A pose with a scale in it is no camera's.
    write("[[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]");
    let e = pbr_gl::Scene::load(&path).unwrap_err().to_string();
    assert!(e.contains("pose") && e.contains(":8:"), "{e}");
}

#[test]
fn the_command_line_gives_the_scene_files_calibrated_camera() {
    // The default scene's file, its camera replaced by intrinsics and a pose, rendered; and
    // the same file as it is, the camera given by --intrinsics and --pose: the same bytes.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/default");
    let text = std::fs::read_to_string(root.join("scene.toml")).unwrap();
    let start = text.find("[camera]").unwrap();
    let end = start + text[start..].find("\n\n").unwrap();
    // About +Y by asin 0.6, looking down -Z rotated: towards the origin from (4.8, 1, 6.4).
    let pose = "[[0.8, 0, -0.6, 4.8], [0, -1, 0, 1.0], [-0.6, 0, -0.8, 6.4], [0, 0, 0, 1]]";
    let calibrated = format!(
        "{}[camera]\nintrinsics = {{ fx = 150.0, fy = 140.0, cx = 70.3, cy = 66.8 }}\npose = {pose}\nnear = 0.1\nfar = 100.0{}",
        &text[..start],
        &text[end..]
    );
    // At the size the flags give; its maps and meshes where they are (it is written elsewhere).
    let calibrated = calibrated
        .replace("width = 1024\n", "width = 160\n")
        .replace("height = 1024\n", "height = 120\n");
    let base = format!("\"{}/", root.display());
    let calibrated = calibrated
        .replace("\"textures/", &format!("{base}textures/"))
        .replace("\"meshes/", &format!("{base}meshes/"));
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("calibrated.toml");
    std::fs::write(&file, calibrated).unwrap();
    let render = |args: &[&str], out: &str| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_pbr-gl"))
            .current_dir(&root)
            .args(["render", "--width", "160", "--height", "120", "-o"])
            .arg(dir.path().join(out))
            .args(args)
            .output()
            .unwrap();
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (ok, err) = render(&[file.to_str().unwrap()], "file.png");
    assert!(ok, "{err}");
    let flags = [
        "scene.toml",
        "--intrinsics",
        "150,140,70.3,66.8",
        "--pose",
        "0.8,0,-0.6,4.8,0,-1,0,1.0,-0.6,0,-0.8,6.4,0,0,0,1",
    ];
    let (ok, err) = render(&flags, "flags.png");
    assert!(ok, "{err}");
    let read = |n: &str| image::open(dir.path().join(n)).unwrap().to_rgba8();
    let (a, b) = (read("file.png"), read("flags.png"));
    let differ = a.pixels().zip(b.pixels()).filter(|(x, y)| x != y).count();
    assert_eq!(differ, 0, "{differ} pixels differ");
    // A scaled pose, a short list and a missing half are refused by name.
    let scaled = "2,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1";
    let (ok, err) = render(
        &[
            "scene.toml",
            "--intrinsics",
            "150,140,70,66",
            "--pose",
            scaled,
        ],
        "x.png",
    );
    assert!(
        !ok && err.contains("--pose") && err.contains("rigid"),
        "{err}"
    );
    let (ok, err) = render(
        &[
            "scene.toml",
            "--intrinsics",
            "150,140,70",
            "--pose",
            flags[4],
        ],
        "x.png",
    );
    assert!(
        !ok && err.contains("--intrinsics takes four numbers"),
        "{err}"
    );
    let (ok, err) = render(&["scene.toml", "--intrinsics", "150,140,70,66"], "x.png");
    assert!(!ok && err.contains("--pose"), "{err}");
    // The file's calibration is for 160 x 120: another size would not line up.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_pbr-gl"))
        .args(["render", "--width", "200", "-o"])
        .arg(dir.path().join("x.png"))
        .arg(&file)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("160x120"), "{err}");
}
