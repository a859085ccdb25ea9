//! The render settings are declared once (`pbr_gl::scene::declared::all`: the frame's, and those
//! a pass declares in its own file): the scene file,
//! the command line and docs/scene-format.md all follow that list, and a value written the same
//! way sets the same thing through either door.

use clap::Parser;
use pbr_gl::render::ssao::SsaoSettings;
use pbr_gl::scene::declared::all;
use pbr_gl::scene::{Look, Overrides, Scene};
use std::path::Path;

#[derive(Parser)]
struct Cli {
    #[command(flatten)]
    overrides: Overrides,
}

/// A scene file of `[render]` lines alone, loaded (its objects do not matter here).
fn scene_with(render: &str) -> pbr_gl::Result<Scene> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(&path, format!("[render]\nlook = \"paper\"\n{render}")).unwrap();
    Scene::load(&path)
}

#[test]
fn every_setting_is_a_documented_key_and_a_flag_and_both_set_the_same() {
    let paper = Look::Paper.settings();
    let viewer = Look::Viewer.settings();
    let mut compared = 0;
    for s in all() {
        // A value other than the paper's default: the viewer look's, or one picked here.
        let word = match s.get(&viewer) {
            w if w != s.get(&paper) && w != "-" => w,
            _ => match s.key {
                "width" | "height" => "320".into(),
                "white_point" => "2.5".into(),
                "shading" => "phong".into(),
                "lighting" => "single-pass".into(),
                "gbuffer" => "material-layer".into(),
                "shadow_filter" => "poisson:8:2".into(),
                "shadow_taps" => "8".into(),
                "shadow_radius" => "2".into(),
                "ssao" => "radius=0.25,samples=8".into(),
                "exposure_ev" => "-1".into(),
                // A pass's switch (bloom): on.
                _ if s.switch => "true".into(),
                other => panic!("pick a value for {other} here"),
            },
        };
        let from_file = scene_with(&format!("{} = \"{word}\"\n", s.key))
            .unwrap_or_else(|e| panic!("{} = \"{word}\": {e}", s.key));
        let flag = format!("--{}={word}", s.flag());
        let cli = Cli::try_parse_from(["pbr-gl", flag.as_str()])
            .unwrap_or_else(|e| panic!("{flag}: {e}"));
        let mut from_flag = scene_with("").unwrap();
        cli.overrides.apply(&mut from_flag).unwrap();
        assert_eq!(from_file.render, from_flag.render, "{} / {flag}", s.key);
        assert_ne!(
            from_file.render, paper,
            "{} = {word} changed nothing",
            s.key
        );
        compared += 1;
    }
    assert_eq!(compared, all().len());
}

#[test]
fn a_bad_value_names_its_key_and_line_or_its_flag() {
    let e = scene_with("\nshadow_taps = 40\n").unwrap_err().to_string();
    assert!(e.contains(":4:") && e.contains("shadow_taps"), "{e}");
    let e = scene_with("shadow_filtr = \"poisson\"\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("did you mean `shadow_filter`"), "{e}");
    let e = scene_with("exposure = 1\nexposure_ev = 2\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("give one of them"), "{e}");
    let e = Cli::try_parse_from(["pbr-gl", "--width", "0"])
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("--width") && e.contains("16384"), "{e}");
    assert!(Cli::try_parse_from(["pbr-gl", "--exposure", "1", "--exposure-ev", "2"]).is_err());
    // A switch: alone, with a value, or off.
    for (args, on) in [
        (&["--ssao"][..], true),
        (&["--ssao=false"][..], false),
        (&["--no-ssao"][..], false),
    ] {
        let cli =
            Cli::try_parse_from(std::iter::once("pbr-gl").chain(args.iter().copied())).unwrap();
        let mut s = scene_with("ssao = true\n").unwrap();
        cli.overrides.apply(&mut s).unwrap();
        assert_eq!(s.render.pass::<SsaoSettings>().enabled, on, "{args:?}");
    }
}

#[test]
fn the_scene_format_table_lists_exactly_the_declared_settings() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md"))
            .unwrap();
    let section = &text[text.find("## `[render]`").unwrap()..];
    let section = &section[..section[3..].find("\n## ").unwrap()];
    let mut documented = Vec::new();
    for row in section.lines().filter(|l| l.starts_with("| `")) {
        let first = row.split('|').nth(1).unwrap();
        documented.extend(first.split('`').skip(1).step_by(2).map(str::to_string));
    }
    let mut declared: Vec<String> = all().iter().map(|s| s.key.to_string()).collect();
    declared.push("look".into());
    documented.sort();
    declared.sort();
    assert_eq!(
        documented, declared,
        "docs/scene-format.md's [render] table"
    );
}

#[test]
fn values_are_checked_together_whatever_their_order() {
    // The viewer look supersamples 2 x 2: 16384 wide is too much with it, fine without it,
    // whether `aa` comes before or after `width`.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    for order in [
        "width = 16384\naa = \"none\"\n",
        "aa = \"none\"\nwidth = 16384\n",
    ] {
        std::fs::write(
            &path,
            format!("[render]\nlook = \"viewer\"\n{order}height = 16\n"),
        )
        .unwrap();
        let s = Scene::load(&path).unwrap_or_else(|e| panic!("{order:?}: {e}"));
        assert_eq!(s.render.width, 16384);
    }
    std::fs::write(
        &path,
        "[render]\nlook = \"viewer\"\nheight = 16\nwidth = 16384\n",
    )
    .unwrap();
    let e = Scene::load(&path).unwrap_err().to_string();
    assert!(e.contains(":4:") && e.contains("supersampled"), "{e}");
    // And on the command line.
    let mut viewer = scene_with("").unwrap();
    viewer.render = Look::Viewer.settings();
    let cli = Cli::try_parse_from([
        "pbr-gl", "--width", "16384", "--height", "16", "--aa", "none",
    ])
    .unwrap();
    cli.overrides.apply(&mut viewer).unwrap();
    let mut viewer = scene_with("").unwrap();
    viewer.render = Look::Viewer.settings();
    let cli = Cli::try_parse_from(["pbr-gl", "--width", "16384"]).unwrap();
    let e = cli.overrides.apply(&mut viewer).unwrap_err().to_string();
    assert!(e.contains("--aa"), "{e}");
}
