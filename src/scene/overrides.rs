//! What the command line may change of a scene: one library type, parsed by clap from the same
//! words as the scene file (each setting's `FromStr`), checked by the same
//! [`RenderSettings::validate`](super::RenderSettings::validate).

use super::settings::declared::{all, apply, key_of, setting, Given, Setting};
use super::{OrbitRig, RenderSettings, Scene};
use crate::error::{Error, Result};

/// Command-line overrides of a scene's settings (`pbr-gl render|view --width 512 --ssao …`).
#[derive(Clone, Debug, Default, clap::Args)]
pub struct Overrides {
    /// The look the settings start from: paper (the paper's frame: scene files) or viewer
    /// (a neutral room environment, PBR Neutral at EV 0, antialiased: glTF files, and scene
    /// files of glTF objects only that set no light). The other flags then change it.
    #[arg(long)]
    pub look: Option<super::Look>,
    /// Number of lights in the original's orbiting rig (adds the rig if the scene has none;
    /// 0 removes it).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(0..=super::MAX_LIGHTS as i64))]
    pub lights: Option<u32>,
    /// Light from an environment: room, studio or sky (generated), or a map (.hdr or .exr,
    /// equirectangular); its diffuse light replaces the flat ambient term.
    #[arg(long, value_name = "FILE|room|studio|sky")]
    pub environment: Option<String>,
    /// Every render setting's flag (`--width`, `--shadow-filter`, `--ssao` …), declared once
    /// with its scene-file key ([`super::settings::declared::all`]).
    #[command(flatten)]
    pub render: RenderFlags,
}

/// The render settings given on the command line, as (key, word), in the declarations' order.
/// Its flags are made from [`all`] the declared settings: `--KEY WORD` with `_` as `-`, and for a switch
/// (`ssao`) `--KEY` alone, `--KEY=WORD` and `--no-KEY`. Each word is checked as clap parses
/// it, by setting it on the defaults, so a bad one is a usage error that names the flag.
#[derive(Clone, Debug, Default)]
pub struct RenderFlags(pub Vec<(&'static str, String)>);

fn no_flag(s: &Setting) -> String {
    format!("no_{}", s.key)
}

impl clap::FromArgMatches for RenderFlags {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let mut given = Vec::new();
        for s in all() {
            if let Some(word) = m.get_one::<String>(s.key) {
                given.push((s.key, word.clone()));
            }
            if s.switch && m.get_flag(&no_flag(s)) {
                given.push((s.key, "false".to_string()));
            }
        }
        Ok(RenderFlags(given))
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

impl clap::Args for RenderFlags {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        all().iter().fold(cmd, |cmd, &s: &&'static Setting| {
            let check = move |word: &str| -> Result<String, String> {
                apply(&mut RenderSettings::default(), s, Given::Word(word))?;
                Ok(word.to_string())
            };
            let mut doc = s.doc.to_string();
            if let Some(first) = doc.get_mut(0..1) {
                first.make_ascii_uppercase();
            }
            let mut arg = clap::Arg::new(s.key)
                .long(s.flag())
                .help(format!("{doc}: {}", s.form))
                .value_name(s.key.to_uppercase())
                .allow_negative_numbers(true)
                .value_parser(check);
            if let Some(other) = s.conflicts {
                arg = arg.conflicts_with(other);
            }
            if !s.switch {
                return cmd.arg(arg);
            }
            let arg = arg
                .num_args(0..=1)
                .require_equals(true)
                .default_missing_value("true");
            let off = clap::Arg::new(no_flag(s))
                .long(format!("no-{}", s.flag()))
                .help(format!("Turn {} off", s.flag()))
                .action(clap::ArgAction::SetTrue)
                .conflicts_with(s.key);
            cmd.arg(arg).arg(off)
        })
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

impl Overrides {
    /// Applies the overrides to `scene`, then checks its settings. Errors name the flag.
    pub fn apply(&self, scene: &mut Scene) -> Result<()> {
        for (key, word) in &self.render.0 {
            let s = setting(key).expect("the flags are made from the declarations");
            s.set(&mut scene.render, Given::Word(word))
                .map_err(|m| Error::Invalid {
                    what: "setting",
                    message: format!("--{} {word}: {m}", s.flag()),
                })?;
        }
        if let Some(e) = &self.environment {
            scene.environment = Some(environment_named(e)?);
        }
        if let Some(n) = self.lights {
            if n as usize > super::MAX_LIGHTS {
                return Err(Error::Invalid {
                    what: "setting",
                    message: format!("--lights {n}: at most {} lights", super::MAX_LIGHTS),
                });
            }
            match (&mut scene.orbit, n) {
                (_, 0) => scene.orbit = None,
                (Some(rig), n) => rig.count = n,
                (None, n) => {
                    scene.orbit = Some(OrbitRig {
                        count: n,
                        ..OrbitRig::default()
                    })
                }
            }
        }
        scene.render.validate().map_err(|e| match e {
            Error::Invalid { what, message } => Error::Invalid {
                what: "setting",
                message: format!("--{}: {message}", key_of(what).replace('_', "-")),
            },
            other => other,
        })?;
        super::budget::check_scene(scene)
    }
}

/// `--environment studio|sky|FILE`: a generated environment or a map, used as it is.
pub fn environment_named(spec: &str) -> Result<super::environment::Environment> {
    use super::environment::{EnvImage, EnvSource, Environment};
    let source = match spec {
        "studio" => EnvSource::Studio,
        "room" => EnvSource::Room,
        "sky" => EnvSource::Sky {
            sun: glam::Vec3::new(0.3, 0.6, -0.74).normalize(),
            turbidity: 3.0,
        },
        path => {
            let p = std::path::Path::new(path);
            let bytes = crate::input::read_limited(
                p,
                crate::input::MAX_IMAGE_FILE_BYTES,
                "an environment map",
            )
            .map_err(|source| Error::Read {
                path: p.to_path_buf(),
                source,
            })?;
            EnvSource::Map(EnvImage::decode(p, &bytes)?)
        }
    };
    Ok(Environment::new(source))
}

/// The scenes built into the program, by name (`--scene NAME`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BuiltinScene {
    /// The default scene: a stone floor and five of the paper's materials.
    Default,
    /// A 7 x 7 grid of spheres, metalness across (0 → 1), roughness down (0 → 1), under four
    /// lights: the material sweep of LearnOpenGL's lighting chapter.
    Spheres,
}

/// The scene the command line names, and what it changes of it (`pbr-gl render|view`).
#[derive(Clone, Debug, Default, clap::Args)]
pub struct SceneChoice {
    /// Scene file (TOML, see docs/scene-format.md) or glTF file (.gltf, .glb; docs/gltf.md).
    /// Without one: the built-in default scene.
    pub scene: Option<std::path::PathBuf>,
    /// A built-in scene instead of a file: default, or spheres (the material sweep).
    #[arg(long = "scene", value_name = "NAME", conflicts_with = "scene")]
    pub builtin: Option<BuiltinScene>,
    /// Which camera of a glTF file to look through, from 0 (default: its first).
    #[arg(long, value_name = "N")]
    pub camera: Option<usize>,
    /// Let glTF files read buffers and images outside their own folder (`../`, absolute
    /// paths): refused by default, as a file from someone else could read any of yours.
    #[arg(long)]
    pub allow_outside_uris: bool,
    /// Time in seconds: where the orbiting lights are (render: default 0; view: freezes time).
    #[arg(long, allow_negative_numbers = true)]
    pub time: Option<f32>,
    /// A calibrated camera instead of the scene's: OpenCV's intrinsics in pixels of the image
    /// (--width x --height), with --pose.
    #[arg(
        long,
        value_name = "FX,FY,CX,CY",
        value_delimiter = ',',
        num_args = 1,
        requires = "pose"
    )]
    pub intrinsics: Option<Vec<f32>>,
    /// The calibrated camera's pose: camera-to-world (x right, y down, z forward), 16 numbers
    /// row by row.
    #[arg(
        long,
        value_name = "M00,M01,..,M33",
        value_delimiter = ',',
        num_args = 1,
        allow_negative_numbers = true,
        requires = "intrinsics"
    )]
    pub pose: Option<Vec<f32>>,
    /// What to change of the scene's settings.
    #[command(flatten)]
    pub overrides: Overrides,
}

impl SceneChoice {
    /// Loads the scene and applies the overrides.
    pub fn load(&self) -> Result<Scene> {
        let bad = |message: String| Error::Invalid {
            what: "command line",
            message,
        };
        super::gltf::allow_outside_uris(self.allow_outside_uris);
        let look = self.overrides.look;
        let mut scene = match (&self.scene, self.camera) {
            (Some(path), None) => Scene::load_with(path, look)?,
            (Some(path), n) if super::is_gltf(path) => {
                Scene::from_gltf_with(path, n, look.unwrap_or(super::Look::Viewer))?
            }
            (_, Some(_)) => {
                return Err(bad(
                    "--camera picks a camera of a glTF file (.gltf, .glb)".into()
                ))
            }
            (None, None) => match self.builtin.unwrap_or(BuiltinScene::Default) {
                BuiltinScene::Default => Scene::default_scene_with(look)?,
                BuiltinScene::Spheres => {
                    let mut scene = Scene::spheres();
                    if let Some(look) = look {
                        scene.apply_look(look);
                    }
                    scene
                }
            },
        };
        self.overrides.apply(&mut scene)?;
        if let (Some(k), Some(pose)) = (&self.intrinsics, &self.pose) {
            scene.camera = calibrated(&scene, k, pose)?;
        }
        if let Some(k) = scene.camera.intrinsics {
            let (w, h) = (scene.render.width, scene.render.height);
            if (k.width, k.height) != (w, h) {
                return Err(bad(format!(
                    "the camera's intrinsics are for {}x{} pixels, not {w}x{h}: render at that size (--width {} --height {}), or scale fx, fy, cx, cy",
                    k.width, k.height, k.width, k.height
                )));
            }
        }
        if let Some(t) = self.time.filter(|t| !t.is_finite()) {
            return Err(bad(format!("--time {t}: give a finite number of seconds")));
        }
        Ok(scene)
    }
}

/// The camera of `--intrinsics FX,FY,CX,CY --pose M00,..,M33`, for `scene`'s image size, its
/// near and far planes kept.
fn calibrated(scene: &Scene, k: &[f32], pose: &[f32]) -> Result<super::Camera> {
    let bad = |message: String| Error::Invalid {
        what: "command line",
        message,
    };
    let [fx, fy, cx, cy] = k else {
        return Err(bad(format!(
            "--intrinsics takes four numbers, fx,fy,cx,cy (got {})",
            k.len()
        )));
    };
    if pose.len() != 16 {
        return Err(bad(format!(
            "--pose takes 16 numbers, the camera-to-world matrix row by row (got {})",
            pose.len()
        )));
    }
    let m = glam::Mat4::from_cols_slice(pose).transpose();
    if !super::is_rigid(&m) {
        return Err(bad(
            "--pose: give a rigid camera-to-world matrix (a rotation with determinant 1 and a translation, last row 0,0,0,1)".into(),
        ));
    }
    let (width, height) = (scene.render.width, scene.render.height);
    let k = super::Intrinsics {
        fx: *fx,
        fy: *fy,
        cx: *cx,
        cy: *cy,
        width,
        height,
    };
    let camera = super::Camera {
        near: scene.camera.near,
        far: scene.camera.far,
        ..super::Camera::from_intrinsics(k, m)
    };
    camera.validate()?;
    Ok(camera)
}
