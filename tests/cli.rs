//! The binary on bad input: a non-zero exit, a one-paragraph error that names the file (and the
//! line where known), and no output file — an existing one is left as it was.

use std::path::Path;
use std::process::Command;

fn pbr_gl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pbr-gl"))
}

/// Runs `render` with `args`, expects failure, returns stderr; checks no output was written.
fn fails(dir: &Path, args: &[&str], expect: &[&str]) -> String {
    let out = dir.join("out.png");
    std::fs::write(&out, b"previous").unwrap();
    let mut child = pbr_gl()
        .arg("render")
        .args(args)
        .arg("-o")
        .arg(&out)
        .env("RUST_LOG", "off")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // A hang (reading a FIFO, say) is a failure, not a stuck suite.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        if std::time::Instant::now() > deadline {
            child.kill().unwrap();
            panic!("{args:?} did not finish within 60 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{args:?} succeeded: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(
        !stderr.trim_end().contains("\n\n"),
        "not one paragraph: {stderr}"
    );
    for e in expect {
        assert!(stderr.contains(e), "{args:?}: {e:?} not in: {stderr}");
    }
    assert_eq!(
        std::fs::read(&out).unwrap(),
        b"previous",
        "the old output was clobbered"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    stderr
}

fn scene_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let plane = pbr_gl::MeshData::plane(2.0, 2.0, 1.0).to_obj("");
    std::fs::write(dir.path().join("plane.obj"), plane).unwrap();
    image::RgbImage::from_pixel(4, 4, image::Rgb([200, 100, 50]))
        .save(dir.path().join("good.png"))
        .unwrap();
    dir
}

#[test]
fn missing_scene_file() {
    let dir = scene_dir();
    let missing = dir.path().join("nope.toml");
    fails(
        dir.path(),
        &[missing.to_str().unwrap()],
        &["nope.toml", "cannot read"],
    );
}

#[test]
fn bad_toml_names_line_and_column() {
    let dir = scene_dir();
    let scene = dir.path().join("bad.toml");
    std::fs::write(&scene, "[render]\nwidth = 64\nexposure = = 0.1\n").unwrap();
    fails(dir.path(), &[scene.to_str().unwrap()], &["bad.toml:3:"]);
    std::fs::write(&scene, "[render]\nwdth = 64\n").unwrap();
    fails(
        dir.path(),
        &[scene.to_str().unwrap()],
        &["bad.toml:2:1", "wdth"],
    );
}

#[test]
fn missing_texture_names_the_texture_and_the_line() {
    let dir = scene_dir();
    let scene = dir.path().join("s.toml");
    std::fs::write(
        &scene,
        "[[object]]\nmesh = \"plane.obj\"\nalbedo = \"textures/missing.png\"\n",
    )
    .unwrap();
    fails(
        dir.path(),
        &[scene.to_str().unwrap()],
        &["s.toml:3:10", "missing.png"],
    );
}

#[test]
fn corrupt_png_is_refused() {
    let dir = scene_dir();
    let good = std::fs::read(dir.path().join("good.png")).unwrap();
    // Truncated in the middle of the image data.
    std::fs::write(dir.path().join("cut.png"), &good[..good.len() / 2]).unwrap();
    std::fs::write(dir.path().join("junk.png"), b"this is not an image").unwrap();
    let scene = dir.path().join("s.toml");
    for name in ["cut.png", "junk.png"] {
        std::fs::write(
            &scene,
            format!("[[object]]\nmesh = \"plane.obj\"\nroughness = \"{name}\"\n"),
        )
        .unwrap();
        fails(dir.path(), &[scene.to_str().unwrap()], &["s.toml:3:", name]);
    }
}

#[test]
fn bad_arguments_are_refused() {
    let dir = scene_dir();
    fails(dir.path(), &["--gamma", "abc"], &["gamma"]);
    fails(dir.path(), &["--width", "0"], &["--width"]);
    fails(dir.path(), &["--exposure", "-1"], &["--exposure"]);
    fails(dir.path(), &["--hdr", "x.png"], &[".exr"]);
}

#[test]
fn the_default_scene_renders_to_png_and_exr() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("x.png");
    let exr = dir.path().join("x.exr");
    let o = pbr_gl()
        .args([
            "render", "--width", "64", "--height", "48", "--lights", "3", "--time", "1.5",
        ])
        .arg("-o")
        .arg(&png)
        .arg("--hdr")
        .arg(&exr)
        .current_dir(dir.path()) // works from any folder: nothing is read from the checkout
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("GL_RENDERER"),
        "the device and renderer are logged: {stderr}"
    );
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (64, 48));
    let hdr = image::open(&exr).unwrap().into_rgba32f();
    assert_eq!(hdr.dimensions(), (64, 48));
    assert!(hdr.pixels().all(|p| p.0.iter().all(|c| c.is_finite())));
    // HDR: some luminance values are above 1 (highlights), which an 8-bit image cannot hold.
    assert!(
        hdr.pixels().any(|p| p[0] > 1.0),
        "no value above 1 in the HDR output"
    );
}

#[test]
fn help_explains_every_option() {
    let o = pbr_gl().args(["render", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    for flag in [
        "--output",
        "--width",
        "--height",
        "--hdr",
        "--lights",
        "--time",
        "--exposure",
        "--gamma",
        "--device",
    ] {
        assert!(help.contains(flag), "{flag} missing from --help");
    }
}

#[test]
fn no_gl_driver_says_what_to_install() {
    let dir = scene_dir();
    // libglvnd with no vendor library: what a machine without Mesa's EGL looks like.
    let out = dir.path().join("out.png");
    let o = pbr_gl()
        .args(["render", "--width", "8", "--height", "8", "-o"])
        .arg(&out)
        .env(
            "__EGL_VENDOR_LIBRARY_FILENAMES",
            dir.path().join("none.json"),
        )
        .env("RUST_LOG", "off")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri"),
        "{stderr}"
    );
    assert!(!out.exists());
}

#[test]
fn fifos_and_devices_are_refused_as_scene_mesh_and_texture_without_hanging() {
    let dir = scene_dir();
    let fifo = dir.path().join("fifo");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    let mut specials = vec!["/dev/zero".to_string()];
    if made {
        specials.push(fifo.display().to_string());
    }
    for special in &specials {
        fails(dir.path(), &[special], &["not a regular file", special]);
        for scene in [
            format!("[[object]]\nmesh = {special:?}\n"),
            format!("[[object]]\nmesh = \"plane.obj\"\nalbedo = {special:?}\n"),
        ] {
            let path = dir.path().join("special.toml");
            std::fs::write(&path, scene).unwrap();
            fails(
                dir.path(),
                &[path.to_str().unwrap()],
                &["special.toml:", "not a regular file"],
            );
        }
    }
}

#[test]
fn a_failing_second_output_leaves_the_first_untouched() {
    let dir = scene_dir();
    let hdr = dir.path().join("missing-dir").join("x.exr");
    fails(
        dir.path(),
        &[
            "--width",
            "8",
            "--height",
            "8",
            "--hdr",
            hdr.to_str().unwrap(),
        ],
        &["x.exr"],
    );
}

/// A PNG of a few bytes declaring 16384x16384 RGB, 8 bits, with no pixel data.
fn huge_png_header() -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = 0xffff_ffffu32;
        for b in bytes {
            c ^= *b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut chunk = |kind: &[u8], data: &[u8]| {
        png.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend(data);
        png.extend(&body);
        png.extend(crc32(&body).to_be_bytes());
    };
    let mut ihdr = Vec::new();
    ihdr.extend(16384u32.to_be_bytes());
    ihdr.extend(16384u32.to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]); // 8-bit RGB
    chunk(b"IHDR", &ihdr);
    chunk(b"IDAT", b"\x78\x9c\x03\x00\x00\x00\x00\x01"); // an empty zlib stream
    chunk(b"IEND", &[]);
    png
}

#[test]
fn an_image_declaring_a_huge_size_is_refused_before_decoding() {
    let dir = scene_dir();
    std::fs::write(dir.path().join("huge.png"), huge_png_header()).unwrap();
    let scene = dir.path().join("huge.toml");
    std::fs::write(
        &scene,
        "[[object]]\nmesh = \"plane.obj\"\nalbedo = \"huge.png\"\n",
    )
    .unwrap();
    let start = std::time::Instant::now();
    fails(
        dir.path(),
        &[scene.to_str().unwrap()],
        &["huge.toml:3:", "huge.png (16384x16384)", "over the budget"],
    );
    // Refused from the header: no 16384² decode (which took seconds and gigabytes).
    assert!(start.elapsed().as_secs_f32() < 10.0);
    // Render targets over the budget are refused too, naming them.
    fails(
        dir.path(),
        &["--width", "16384", "--height", "16384"],
        &["render targets at 16384x16384"],
    );
}

#[test]
fn the_material_sweep_renders_by_name_and_names_conflict_with_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("spheres.png");
    let o = pbr_gl()
        .args([
            "render", "--scene", "spheres", "--width", "64", "--height", "64", "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(image::open(&out).unwrap().width(), 64);
    let o = pbr_gl()
        .args(["render", "scene.toml", "--scene", "spheres", "-o"])
        .arg(dir.path().join("x.png"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--scene") && !dir.path().join("x.png").exists(),
        "{err}"
    );
}

#[test]
fn dump_passes_writes_every_view_it_can_make() {
    let dir = tempfile::tempdir().unwrap();
    let dump = dir.path().join("handout");
    let o = pbr_gl()
        .args(["render", "--width", "48", "--height", "48", "-o"])
        .arg(dir.path().join("final.png"))
        .arg("--dump-passes")
        .arg(&dump)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let names = pbr_gl::render::Inspect::names();
    for name in &names {
        let file = dump.join(format!("{name}.png"));
        // Without SSAO the frame has no ao buffer, without bloom no glow, without an
        // environment no environment views: those are skipped.
        let skipped = ["ao", "bloom", "environment", "irradiance", "ibl"].contains(name);
        assert_eq!(file.exists(), !skipped, "{}", file.display());
    }
    assert!(names.len() >= 18);
}

/// `--dump-passes` is part of the all-or-nothing write: when another output fails, no view's
/// PNG is left behind, and a folder it made is gone again.
#[test]
fn a_failing_output_leaves_no_dumped_views() {
    let dir = scene_dir();
    let dump = dir.path().join("views");
    let hdr = dir.path().join("missing-dir").join("x.exr");
    let d = dump.to_str().unwrap();
    fails(
        dir.path(),
        &[
            "--width",
            "8",
            "--height",
            "8",
            "--dump-passes",
            d,
            "--hdr",
            hdr.to_str().unwrap(),
        ],
        &["x.exr"],
    );
    assert!(!dump.exists(), "the views' folder was left behind");
}

/// An output naming one of the render's inputs (here the scene's albedo map) is refused before
/// anything is written, and the input is left as it was.
#[test]
fn an_output_that_would_overwrite_an_input_is_refused() {
    let dir = scene_dir();
    let toml = "[render]\nwidth = 8\nheight = 8\n[[object]]\nmesh = \"plane.obj\"\nalbedo = \"good.png\"\n";
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, toml).unwrap();
    let map = dir.path().join("good.png");
    let before = std::fs::read(&map).unwrap();
    for (flag, target) in [("-o", map.clone()), ("--hdr", dir.path().join("scene.exr"))] {
        let mut args = vec!["render".to_string(), scene.display().to_string()];
        match flag {
            "-o" => args.extend(["-o".into(), target.display().to_string()]),
            _ => {
                // An .exr named like the scene file is fine: not an input.
                args.extend(["-o".into(), dir.path().join("ok.png").display().to_string()]);
                args.extend(["--hdr".into(), target.display().to_string()]);
            }
        }
        let o = pbr_gl().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        if flag == "-o" {
            assert!(!o.status.success(), "{err}");
            assert!(
                err.contains("one of this render's inputs") && err.contains("good.png"),
                "{err}"
            );
            assert_eq!(
                std::fs::read(&map).unwrap(),
                before,
                "the map was overwritten"
            );
        } else {
            assert!(o.status.success(), "{err}");
        }
    }
}

/// A camera that sees none of the objects still renders (the background), with a warning
/// that says so.
#[test]
fn a_camera_that_sees_nothing_is_warned_about() {
    let dir = scene_dir();
    let toml = "[render]\nwidth = 8\nheight = 8\n[camera]\neye = [0.0, 1.0, 5.0]\ntarget = [0.0, 1.0, 10.0]\n\
                [[object]]\nmesh = \"plane.obj\"\n";
    let scene = dir.path().join("away.toml");
    std::fs::write(&scene, toml).unwrap();
    let out = dir.path().join("away.png");
    let o = pbr_gl()
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && out.exists(), "{err}");
    assert!(err.contains("sees none of the scene's 1 objects"), "{err}");
}
