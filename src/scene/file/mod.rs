//! The TOML scene file: parsing with exact error positions, then loading what it names.
//! The format is documented in `docs/scene-format.md`.

mod assets;
mod camera;
mod convert;
mod schema;
mod spans;
mod values;

use super::source::{DirSource, EmbeddedSource, Source};
use super::{Look, Scene};
use crate::error::{Error, Result};
use assets::Ctx;
pub(crate) use camera::frame_scene;
use camera::{camera, needs_framing};
use convert::orbit_rig;
use schema::{LightsFile, SceneFile};
use spans::{key_before, line_col, plain_words};
use std::collections::HashMap;
use std::path::Path;
use toml::Spanned;
pub(crate) fn load_path(path: &Path, look: Option<Look>) -> Result<Scene> {
    let bytes = crate::input::read_limited(path, crate::input::MAX_SCENE_BYTES, "a scene file")
        .map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
    let text = String::from_utf8(bytes).map_err(|e| Error::Scene {
        path: path.to_path_buf(),
        line: 0,
        column: 0,
        message: format!("is not UTF-8 text ({e}); save it as UTF-8"),
    })?;
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    load_text(&text, path, &DirSource(base), look)
}

pub(crate) fn load_embedded(
    files: &'static [(&'static str, &'static [u8])],
    look: Option<Look>,
) -> Result<Scene> {
    let src = EmbeddedSource(files);
    let bytes = src
        .read("scene.toml", 0, "")
        .map_err(|source| Error::Read {
            path: src.show("scene.toml"),
            source,
        })?;
    let text = String::from_utf8(bytes).expect("the built-in scene is UTF-8");
    load_text(&text, &src.show("scene.toml"), &src, look)
}

/// The look the settings start from: `given` (the command line's), else the file's
/// `[render] look`, else the viewer's for a file of glTF objects only that sets no light and no
/// environment, else the paper's.
fn look_of(ctx: &Ctx, file: &SceneFile, given: Option<Look>) -> Result<Look> {
    let look = given;
    let look_key = file
        .render
        .as_ref()
        .and_then(|r| r.iter().find(|(k, _)| k.get_ref() == "look"));
    let look_word = match look_key {
        Some((_, v)) => match v.get_ref() {
            toml::Value::String(w) => Some(Spanned::new(v.span(), w.clone())),
            other => {
                return Err(ctx.err_at(
                    v.span(),
                    format!("`look` got {other}, expected \"paper\" or \"viewer\""),
                ))
            }
        },
        None => None,
    };
    Ok(match (look, look_word.as_ref()) {
        (Some(look), _) => look,
        (None, Some(word)) => ctx.word(word)?,
        (None, None) => {
            let gltf_only = !file.object.is_empty() && file.object.iter().all(|o| o.gltf.is_some());
            let lit = !file.light.is_empty() || file.lights.is_some() || file.environment.is_some();
            if gltf_only && !lit {
                Look::Viewer
            } else {
                Look::Paper
            }
        }
    })
}

/// Parses scene-file text ([`look_of`] picks the look).
/// The look the settings start from: `look` (the command line's),
/// else the file's `[render] look`, else the viewer's for a file of glTF objects only that
/// sets no light and no environment, else the paper's.
pub(crate) fn load_text(
    text: &str,
    name: &Path,
    src: &dyn Source,
    look: Option<Look>,
) -> Result<Scene> {
    // Counted before parsing: a file of a million tables would take gigabytes to parse.
    for (header, max, what) in [
        ("[[object]]", super::MAX_OBJECTS, "objects"),
        ("[[light]]", super::MAX_LIGHTS, "lights"),
    ] {
        let n = text
            .lines()
            .filter(|l| l.trim_start().starts_with(header))
            .count();
        if n > max {
            return Err(Error::Scene {
                path: name.to_path_buf(),
                line: 0,
                column: 0,
                message: format!("has {n} {header} tables; at most {max} {what} fit in a scene"),
            });
        }
    }
    let file: SceneFile = toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
        let message = plain_words(e.message().trim());
        let message = match e.span().and_then(|s| key_before(text, s.start)) {
            Some(key) => format!("`{key}` {message}"),
            None => message.to_string(),
        };
        Error::Scene {
            path: name.to_path_buf(),
            line,
            column,
            message,
        }
    })?;
    let mut ctx = Ctx {
        text,
        name,
        src,
        meshes: HashMap::new(),
        images: HashMap::new(),
    };
    let mut scene = Scene::default();
    let look = look_of(&ctx, &file, look)?;
    scene.render = look.settings();
    if let Some(r) = &file.render {
        ctx.render(r, &mut scene.render)?;
    }
    ctx.prefetch_images(&file.object);
    ctx.objects(&file.object, &mut scene)?;
    ctx.lights(&file.light, &mut scene)?;
    if let Some(LightsFile { orbit: Some(o) }) = &file.lights {
        scene.orbit = Some(orbit_rig(o));
    }
    scene.environment = match &file.environment {
        Some(e) => Some(ctx.environment(e)?),
        None => look.environment(),
    };
    let size = (scene.render.width, scene.render.height);
    scene.camera = camera(&ctx, file.camera.as_ref(), look, size)?;
    let lights = scene.lights.len() + scene.orbit.map_or(0, |o| o.count as usize);
    if lights > super::MAX_LIGHTS {
        return Err(ctx.whole_file(format!(
            "has {lights} lights ({} [[light]] and the rig's {}): at most {} in a frame",
            scene.lights.len(),
            scene.orbit.map_or(0, |o| o.count),
            super::MAX_LIGHTS
        )));
    }
    super::budget::check(super::budget::items(&scene), None)
        .map_err(|m| ctx.whole_file(format!("the scene {m}")))?;
    let (lo, hi) = scene.bounds();
    if !(hi - lo).length().is_finite() {
        return Err(ctx.whole_file(format!(
            "places its objects between {lo} and {hi}: too far apart to frame or to shade in 32-bit floats; fix the `translate` / `scale` keys or the meshes"
        )));
    }
    if needs_framing(file.camera.as_ref()) && !scene.objects.is_empty() {
        frame_scene(
            &mut scene,
            file.camera.as_ref().is_none_or(|c| c.target.is_none()),
        );
    }
    Ok(scene)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Camera, RenderSettings};
    use glam::Vec3;

    fn parse(text: &str) -> Result<Scene> {
        load_text(
            text,
            Path::new("test.toml"),
            &DirSource(std::path::PathBuf::from(".")),
            None,
        )
    }

    fn scene_error(text: &str) -> (usize, usize, String) {
        match parse(text) {
            Err(Error::Scene {
                line,
                column,
                message,
                ..
            }) => (line, column, message),
            Err(e) => panic!("not a scene error: {e}"),
            Ok(_) => panic!("parsed"),
        }
    }

    #[test]
    fn empty_file_gives_the_original_defaults() {
        let s = parse("").unwrap();
        assert_eq!(s.render, RenderSettings::default());
        assert_eq!(s.camera, Camera::default());
        assert!(s.objects.is_empty() && s.lights.is_empty() && s.orbit.is_none());
    }

    #[test]
    fn unknown_keys_and_bad_values_point_at_line_and_column() {
        let (l, c, m) = scene_error("[render]\nwidth = 64\nexposur = 0.1\n");
        assert_eq!((l, c), (3, 1), "{m}");
        assert!(m.contains("exposur"), "{m}");
        let (l, _, m) = scene_error("[render]\ngamma = \"srbg\"\n");
        assert_eq!(l, 2);
        assert!(m.contains("srbg"), "{m}");
        let (l, _, m) = scene_error("[render]\nambient = \"4d479\"\n");
        assert_eq!(l, 2);
        assert!(m.contains("hex"), "{m}");
        let (l, _, _) = scene_error("[render]\nwidth = 0\n");
        assert_eq!(l, 2);
        let (l, _, _) = scene_error("[render]\nexposure = \"high\"\n");
        assert_eq!(l, 2);
    }

    #[test]
    fn missing_mesh_names_the_file_and_the_line() {
        let (l, c, m) = scene_error("\n[[object]]\nmesh = \"nope/missing.obj\"\n");
        assert_eq!((l, c), (3, 8));
        assert!(m.contains("missing.obj"), "{m}");
    }

    #[test]
    fn lights_and_colours_parse() {
        let s = parse(
            "[render]\ngamma = \"srgb\"\nambient = [0.1, 0.2, 0.3]\n\
             [[light]]\nposition = [1, 2, 3]\ncolor = \"ff0000\"\nintensity = 10\n\
             [lights]\norbit = { count = 3, radius = 5.0 }\n",
        )
        .unwrap();
        assert_eq!(s.render.gamma, crate::scene::Gamma::Srgb);
        assert_eq!(s.render.ambient, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(s.lights[0].color, Vec3::X);
        assert_eq!(s.lights_at(0.0).len(), 4);
    }

    #[test]
    fn a_texture_on_a_mesh_without_uvs_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("nouv.obj"),
            "v 0 0 0\nv 1 0 0\nv 0 0 -1\nf 1 2 3\n",
        )
        .unwrap();
        image::GrayImage::from_pixel(2, 2, image::Luma([100]))
            .save(dir.path().join("r.png"))
            .unwrap();
        let text = "[[object]]\nmesh = \"nouv.obj\"\nroughness = \"r.png\"\n";
        let e = load_text(
            text,
            Path::new("s.toml"),
            &DirSource(dir.path().to_path_buf()),
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("s.toml:2:8") && e.contains("nouv.obj") && e.contains("texture coordinates"),
            "{e}"
        );
        // Constant maps are fine without UVs.
        let text = "[[object]]\nmesh = \"nouv.obj\"\nroughness = 0.3\n";
        assert!(load_text(
            text,
            Path::new("s.toml"),
            &DirSource(dir.path().to_path_buf()),
            None,
        )
        .is_ok());
    }

    #[test]
    fn every_number_is_checked_where_it_is_written_and_named() {
        let obj = "[[object]]\nmesh = \"m.obj\"\n";
        let cases: Vec<(String, usize, &str)> = vec![
            ("[render]\nexposure = nan\n".into(), 2, "`exposure`"),
            ("[[light]]\nposition = [0, nan, 0]\n".into(), 2, "`position`"),
            ("[[light]]\nposition = [0, 1, 0]\nintensity = inf\n".into(), 3, "`intensity`"),
            ("[[light]]\nposition = [0, 1, 0]\nintensity = -5\n".into(), 3, "≥ 0"),
            ("[lights]\norbit = { intensity = nan }\n".into(), 2, "`intensity`"),
            ("[lights]\norbit = { center = [inf, 0, 0] }\n".into(), 2, "`center`"),
            ("[lights]\norbit = { swing = nan }\n".into(), 2, "`swing`"),
            ("[lights]\norbit = { count = 100000 }\n".into(), 2, "0..=256"),
            ("[camera]\neye = [nan, 0, 0]\n".into(), 2, "`eye`"),
            ("[camera]\ntarget = [0, inf, 0]\n".into(), 2, "`target`"),
            ("[camera]\neye = [0, 0, 0]\n".into(), 2, "at `target`"),
            ("[camera]\nfov_y = 180\n".into(), 2, "below 170"),
            ("[camera]\nfov_y = 179.9\n".into(), 2, "below 170"),
            ("[camera]\nnear = 1.0\nfar = 1.0\n".into(), 3, "less than `far`"),
            ("[camera]\nnear = 2.0\nfar = 1.0\n".into(), 3, "less than `far`"),
            ("[camera]\norbit = { phi = 95 }\n".into(), 2, "±90"),
            ("[camera]\norbit = { theta = 1 }\neye = [1, 2, 3]\n".into(), 3, "give one"),
            ("[render]\nshadow_bias = { constant = nan }\n".into(), 2, "`constant`"),
            (format!("{obj}rotate = [nan, 0, 0]\n"), 3, "`rotate`"),
            (format!("{obj}translate = [0, 0, inf]\n"), 3, "`translate`"),
            (format!("{obj}scale = [1, 0, 1]\n"), 3, "non-zero"),
            (format!("{obj}albedo = [nan, 0, 0]\n"), 3, "`albedo`"),
            ("[[light]]\nkind = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ninner = 0\nouter = 0\n".into(), 6, "above 0"),
        ];
        for (text, line, want) in cases {
            let (l, _, m) = scene_error(&text);
            assert!(m.contains(want) && l == line, "{text:?}: line {l}: {m}");
        }
    }

    #[test]
    fn too_many_tables_are_counted_before_parsing() {
        let text = "[[object]]\nmesh = \"a.obj\"\n".repeat(100_000);
        let start = std::time::Instant::now();
        let (l, _, m) = scene_error(&text);
        assert!(l == 0 && m.contains("100000 [[object]] tables"), "{m}");
        assert!(start.elapsed().as_secs_f32() < 2.0);
        let e = parse(&"[[light]]\nposition = [0, 1, 0]\n".repeat(300)).unwrap_err();
        assert!(e.to_string().contains("at most 256 lights"), "{e}");
    }

    #[test]
    fn serde_jargon_becomes_plain_words() {
        for (text, want, not) in [
            (
                "[render]\nwidth = \"big\"\n",
                "expected a whole number",
                "i64",
            ),
            (
                "[camera]\norbit = [1, 2]\n",
                "expected a table",
                "OrbitFile",
            ),
            ("camera = 5\n", "expected a table", "CameraFile"),
            (
                "[lights]\norbit = { count = 1.5 }\n",
                "the number `1.5`",
                "floating point",
            ),
        ] {
            let (_, _, m) = scene_error(text);
            assert!(m.contains(want) && !m.contains(not), "{text:?}: {m}");
        }
    }

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }
}
