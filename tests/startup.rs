//! What keeps start-up short (docs/performance.md): a frame compiles only the programs it
//! draws, and the tone map only its own operator's; a shader reload still checks every file's
//! every branch.

mod common;

use pbr_gl::render::ssao::SsaoSettings;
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
    // G-buffer, ambient, the 2D shadow map, the paper's lighting, emissive, tone map: each
    // compiled at its first draw, so a frame with one spot light compiles neither the loop
    // nor the cube map's program.
    assert_eq!(plain, 6, "of {declared}");
    scene.render.pass_mut::<SsaoSettings>().enabled = true;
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
    // A reload compiles each define's every value of every shader (an error in any file's any
    // branch is reported) and the programs in use, and keeps those, so that the viewer's live
    // GL objects stay as they were.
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

#[test]
fn a_shader_error_at_first_use_is_an_error_with_file_and_line_not_a_panic() {
    // Sources that compile for a plain frame, with FXAA's broken: the frame that first draws
    // FXAA returns the driver's error, named by file and line, and the renderer goes on.
    let dir = std::env::temp_dir().join(format!("pbr-gl-first-use-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let source = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    for f in std::fs::read_dir(&source).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, dir.join(f.file_name().unwrap())).unwrap();
    }
    let fxaa = dir.join("fxaa.frag");
    let text = std::fs::read_to_string(&fxaa).unwrap();
    let line = 1 + text
        .lines()
        .position(|l| l.starts_with("void main"))
        .unwrap();
    std::fs::write(&fxaa, text.replacen("void main", "nonsense; void main", 1)).unwrap();
    let shaders = pbr_gl::render::Shaders::load_dir(&dir).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut h = common::renderer();
    let gl = h.renderer().gl().clone();
    let mut r = pbr_gl::render::Renderer::with_shaders(gl, &shaders).unwrap();
    let mut scene = Scene::default_scene().unwrap();
    scene.render.width = 32;
    scene.render.height = 32;
    let gpu = r.upload(&scene).unwrap();
    let view = pbr_gl::render::View::of(&scene, 0.0);
    r.render(&gpu, &view).unwrap();
    let mut fxaa_view = view.clone();
    fxaa_view.settings.aa = pbr_gl::scene::Antialiasing::Fxaa;
    let e = r
        .render(&gpu, &fxaa_view)
        .err()
        .expect("FXAA does not compile")
        .to_string();
    assert!(e.contains(&format!("fxaa.frag:{line}")), "{e}");
    r.render(&gpu, &view).unwrap();
}
