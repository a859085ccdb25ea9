//! The viewer in a real window under Xvfb (`xvfb-run -a`): scripted frames, a screenshot that
//! matches the headless render, a scripted resize, and every view on screen.
//! Without xvfb-run these tests say they are skipped — unless `PBR_GL_REQUIRE_XVFB=1` (set by
//! `.ci/run`), which makes its absence a failure.

mod common;

use std::path::Path;
use std::process::Command;

fn xvfb() -> bool {
    let found = Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        if std::env::var("PBR_GL_REQUIRE_XVFB").as_deref() == Ok("1") {
            panic!("xvfb-run is required (PBR_GL_REQUIRE_XVFB=1) but not installed: apt-get install xvfb xauth");
        }
        eprintln!("SKIPPED: xvfb-run is not installed (apt-get install xvfb xauth)");
    }
    found
}

fn view(args: &[&str]) -> std::process::Output {
    Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x1024x24"])
        .arg(env!("CARGO_BIN_EXE_pbr-gl"))
        .arg("view")
        .args(args)
        .env("RUST_LOG", "pbr_gl=info")
        .output()
        .unwrap()
}

fn headless(dir: &Path, w: u32, h: u32) -> image::RgbaImage {
    let out = dir.join(format!("headless-{w}x{h}.png"));
    let o = Command::new(env!("CARGO_BIN_EXE_pbr-gl"))
        .args([
            "render",
            "--time",
            "0",
            "--width",
            &w.to_string(),
            "--height",
            &h.to_string(),
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    image::open(out).unwrap().into_rgba8()
}

fn matches(a: &image::RgbaImage, b: &image::RgbaImage) {
    let (stats, _, mut p) = pbr_gl::compare::flip(a, b).unwrap();
    eprintln!("window vs headless: {stats}");
    assert!(stats.mean <= 0.01 && p(0.99) <= 0.1, "{stats}");
}

#[test]
fn thirty_frames_then_a_screenshot_that_matches_the_headless_render() {
    if !xvfb() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("shot.png");
    let o = view(&[
        "--width",
        "160",
        "--height",
        "128",
        "--frames",
        "30",
        "--time",
        "0",
        "--screenshot",
        shot.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("GL_RENDERER"), "{stderr}");
    let shot = image::open(&shot).unwrap().into_rgba8();
    assert_eq!(shot.dimensions(), (160, 128));
    matches(&shot, &headless(dir.path(), 160, 128));
}

#[test]
fn a_scripted_resize_gives_a_screenshot_at_the_new_size() {
    if !xvfb() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("resized.png");
    let o = view(&[
        "--width",
        "128",
        "--height",
        "128",
        "--frames",
        "20",
        "--time",
        "0",
        "--resize",
        "200x120@5",
        "--screenshot",
        shot.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let shot = image::open(&shot).unwrap().into_rgba8();
    assert_eq!(shot.dimensions(), (200, 120));
    matches(&shot, &headless(dir.path(), 200, 120));
}

#[test]
fn every_view_runs_in_the_window() {
    if !xvfb() {
        return;
    }
    for name in pbr_gl::render::Inspect::names() {
        let o = view(&[
            "--width", "64", "--height", "64", "--frames", "3", "--time", "0", "--view", name,
        ]);
        assert!(
            o.status.success(),
            "--view {name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn a_short_soak_keeps_gl_objects_and_memory_flat() {
    if !xvfb() {
        return;
    }
    // 500 frames, a new window size every 100 and a shader reload at 500 (the long run, 10,000
    // frames, is in docs/reliability.md).
    let o = view(&[
        "--width", "96", "--height", "96", "--frames", "500", "--time", "0", "--soak",
    ]);
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{log}");
    let line = log
        .lines()
        .find(|l| l.contains("soak:"))
        .expect("a soak report");
    let number_after = |key: &str| -> f64 {
        let at = line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len();
        line[at..]
            .trim_start()
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+'))
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let objects = &line[line.find("live GL objects").expect("objects in the report")..];
    let counts: Vec<f64> = objects
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    // "live GL objects N after 100 frames, M at the end"
    let (before, after) = (counts[0], counts[2]);
    assert_eq!(before, after, "GL objects leaked: {line}");
    let growth = number_after("at the end (");
    assert!(growth <= 5.0, "resident memory grew {growth}%: {line}");
}

/// `pbr-gl view` takes glTF files (and the built-in sweep) as `render` does: the Khronos
/// Avocado through its first (framing) camera, ten frames and a screenshot that matches the
/// headless render of the same file.
#[test]
fn the_viewer_opens_a_gltf_file_and_matches_its_headless_render() {
    if !xvfb() {
        return;
    }
    let Some(shared) =
        common::shared_assets("the_viewer_opens_a_gltf_file_and_matches_its_headless_render")
    else {
        return;
    };
    let file = shared.join("khronos-gltf/Avocado/Avocado.gltf");
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("avocado-window.png");
    let size = ["--width", "128", "--height", "128"];
    let mut args = vec![file.to_str().unwrap()];
    args.extend(size);
    args.extend([
        "--frames",
        "10",
        "--time",
        "0",
        "--screenshot",
        shot.to_str().unwrap(),
    ]);
    let o = view(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("avocado-headless.png");
    let r = Command::new(env!("CARGO_BIN_EXE_pbr-gl"))
        .arg("render")
        .arg(&file)
        .args(size)
        .args(["--time", "0", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    matches(
        &image::open(&shot).unwrap().into_rgba8(),
        &image::open(&out).unwrap().into_rgba8(),
    );
}

/// The panel (`--ui`): drawn over the window every frame, it leaves the renderer's frames as
/// they were (the screenshot still matches the headless render), covers the top-left of the
/// window (its picture there differs from the frame) and nothing far from it, and its cost
/// is logged.
#[test]
fn the_panel_draws_over_the_window_and_leaves_the_frame_as_it_was() {
    if !xvfb() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("shot.png");
    let o = view(&[
        "--width",
        "512",
        "--height",
        "384",
        "--frames",
        "12",
        "--time",
        "0",
        "--ui",
        "--screenshot",
        shot.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("panel: "), "{stderr}");
    let frame = image::open(&shot).unwrap().into_rgba8();
    matches(&frame, &headless(dir.path(), 512, 384));
    let window = image::open(dir.path().join("shot-window.png"))
        .unwrap()
        .into_rgba8();
    assert_eq!(window.dimensions(), frame.dimensions());
    let mean_diff = |x0: u32, y0: u32, x1: u32, y1: u32| {
        let mut sum = 0u64;
        for y in y0..y1 {
            for x in x0..x1 {
                let (a, b) = (window.get_pixel(x, y), frame.get_pixel(x, y));
                sum += (0..3)
                    .map(|c| (a[c] as i64 - b[c] as i64).unsigned_abs())
                    .sum::<u64>();
            }
        }
        sum as f64 / (3 * (x1 - x0) * (y1 - y0)) as f64
    };
    let (panel, far) = (mean_diff(10, 30, 200, 120), mean_diff(400, 300, 512, 384));
    eprintln!("window vs frame: {panel:.1} under the panel, {far:.2} far from it");
    assert!(panel > 10.0 && far < 1.0, "{panel} {far}");
}
