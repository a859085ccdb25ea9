//! What keeps start-up short (docs/performance.md): a frame compiles only the programs it
//! draws, and the tone map only its own operator's; a shader reload still checks them all.

mod common;

use pbr_gl::Scene;

#[test]
fn a_frame_compiles_only_the_programs_it_draws() {
    let mut r = common::renderer();
    let (none, declared) = r.renderer().programs_compiled();
    assert_eq!(none, 0, "nothing before the first frame");
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 32;
    scene.render.height = 32;
    r.render(&scene, 0.0).unwrap();
    let (plain, _) = r.renderer().programs_compiled();
    // G-buffer, ambient, two shadow programs, two lighting programs, emissive, tone map.
    assert_eq!(plain, 8, "of {declared}");
    scene.render.ssao.enabled = true;
    scene.render.aa = pbr_gl::scene::Antialiasing::Fxaa;
    r.render(&scene, 0.0).unwrap();
    assert_eq!(
        r.renderer().programs_compiled().0,
        plain + 4,
        "SSAO's two, the ambient pass's SSAO variant and FXAA"
    );
    scene.render.tonemap = pbr_gl::scene::ToneMapper::Agx;
    r.render(&scene, 0.0).unwrap();
    assert_eq!(
        r.renderer().programs_compiled().0,
        plain + 5,
        "and AgX's tone map"
    );
    // A reload compiles every program (an error in any file is reported) and keeps those
    // in use, so that the viewer's live GL objects stay as they were.
    r.renderer()
        .reload_shaders(&pbr_gl::render::Shaders::builtin())
        .unwrap();
    assert_eq!(r.renderer().programs_compiled(), (plain + 5, declared));
    // An error in a program no frame has drawn yet (SSAO's blur is in use; the environment's
    // pass is not) is still reported, and the last good programs stay.
    let dir = std::env::temp_dir().join(format!("pbr-gl-startup-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let source = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    for f in std::fs::read_dir(&source).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, dir.join(f.file_name().unwrap())).unwrap();
    }
    let env = dir.join("environment.frag");
    let text = std::fs::read_to_string(&env).unwrap();
    std::fs::write(&env, text.replacen("void main", "nonsense; void main", 1)).unwrap();
    let broken = pbr_gl::render::Shaders::load_dir(&dir).unwrap();
    let e = r
        .renderer()
        .reload_shaders(&broken)
        .unwrap_err()
        .to_string();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(e.contains("environment.frag"), "{e}");
    assert_eq!(r.renderer().programs_compiled(), (plain + 5, declared));
    r.render(&scene, 0.0).unwrap();
}
