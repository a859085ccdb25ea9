//! The built-in default scene at 256² against its committed golden image (FLIP, see
//! `pbr_gl::compare::DEFAULT_THRESHOLDS`). Rewrite the golden with `PBR_GL_BLESS=1`.

mod common;

use std::path::Path;

#[test]
fn the_default_scene_matches_its_golden_image() {
    let mut scene = pbr_gl::Scene::default_scene().unwrap();
    scene.render.width = 256;
    scene.render.height = 256;
    let frame = common::renderer().render(&scene, 0.0).unwrap();
    common::assert_finite("default scene", &frame.luminance);
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/default-256.png");
    let stats = pbr_gl::compare::compare_with_golden(
        &frame.image,
        &golden,
        pbr_gl::compare::DEFAULT_THRESHOLDS,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("default scene: {stats}");
}

#[test]
fn a_changed_scene_fails_the_golden_check() {
    // The check can fail: moving the camera is caught.
    let mut scene = pbr_gl::Scene::default_scene().unwrap();
    scene.render.width = 256;
    scene.render.height = 256;
    scene.camera.theta_deg += 10.0;
    let frame = common::renderer().render(&scene, 0.0).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let golden = dir.path().join("default-256.png");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/default-256.png"),
        &golden,
    )
    .unwrap();
    if std::env::var(pbr_gl::compare::BLESS_VAR).as_deref() == Ok("1") {
        return; // blessing: nothing to compare
    }
    let err = pbr_gl::compare::compare_with_golden(
        &frame.image,
        &golden,
        pbr_gl::compare::DEFAULT_THRESHOLDS,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("differs"), "{err}");
    assert!(dir.path().join("default-256-diff.png").exists());
}
