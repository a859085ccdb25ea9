//! What the command line may change of a scene: one library type, parsed by clap from the same
//! words as the scene file (each setting's `FromStr`), checked by the same
//! [`RenderSettings::validate`](super::RenderSettings::validate).

use super::{GBufferLayout, Gamma, LightingMode, OrbitRig, Scene, ShadowCull, ShadowFilter};
use crate::error::{Error, Result};

/// Command-line overrides of a scene's settings (`pbr-gl render|view --width 512 --ssao …`).
#[derive(Clone, Debug, Default, clap::Args)]
pub struct Overrides {
    /// The look the settings start from: paper (the paper's frame: scene files) or viewer
    /// (a neutral room environment, PBR Neutral at EV 0, antialiased: glTF files, and scene
    /// files of glTF objects only that set no light). The other flags then change it.
    #[arg(long)]
    pub look: Option<super::Look>,
    /// Image width in pixels (default: the scene's, 1024).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=super::MAX_SIZE as i64))]
    pub width: Option<u32>,
    /// Image height in pixels (default: the scene's, 1024).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=super::MAX_SIZE as i64))]
    pub height: Option<u32>,
    /// Number of lights in the original's orbiting rig (adds the rig if the scene has none;
    /// 0 removes it).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(0..=super::MAX_LIGHTS as i64))]
    pub lights: Option<u32>,
    /// Exposure for tone mapping, 1 − exp(−L·exposure) (default: the scene's, 0.1).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "exposure_ev")]
    pub exposure: Option<f32>,
    /// Exposure in stops: the luminance times 2^EV before tone mapping.
    #[arg(long, allow_negative_numbers = true, value_name = "EV")]
    pub exposure_ev: Option<f32>,
    /// Tone mapper: paper (1 − exp(−x), the default), reinhard, aces, pbr-neutral, agx, linear.
    #[arg(long)]
    pub tonemap: Option<super::ToneMapper>,
    /// Antialiasing: none (the default), fxaa, ssaa2, ssaa4 or ssaa8 (supersampling).
    #[arg(long)]
    pub aa: Option<super::Antialiasing>,
    /// Shading model: pbr (the paper's Cook-Torrance, the default) or phong (Blinn-Phong with
    /// converted parameters, for the paper's comparison).
    #[arg(long)]
    pub shading: Option<super::Shading>,
    /// Light from an environment: room, studio or sky (generated), or a map (.hdr or .exr,
    /// equirectangular); its diffuse light replaces the flat ambient term.
    #[arg(long, value_name = "FILE|room|studio|sky")]
    pub environment: Option<String>,
    /// Gamma: a number (pow(c, 1/gamma)) or "srgb" for the exact sRGB curve (default: the scene's, 2.2).
    #[arg(long)]
    pub gamma: Option<Gamma>,
    /// Shadow map side in texels (default: the scene's, 512).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=super::MAX_SIZE as i64))]
    pub shadow_map_size: Option<u32>,
    /// Faces culled by the shadow pass: front (the paper's), back, none, or material (a
    /// single-sided object's back faces, as the G-buffer pass culls them: the viewer look's).
    #[arg(long)]
    pub shadow_cull: Option<ShadowCull>,
    /// Shadow bias as CONSTANT,SLOPE[,NORMAL]: glPolygonOffset units, then the normal offset
    /// in shadow-map texels, e.g. 2,1.5 or 1,1.5,1.
    #[arg(long, value_name = "CONSTANT,SLOPE[,NORMAL]", value_parser = parse_bias, allow_negative_numbers = true)]
    pub shadow_bias: Option<(f32, f32, f32)>,
    /// Shadow filter: hardware (2x2 comparison) or poisson[:TAPS[:RADIUS]] (e.g. poisson:16:2).
    #[arg(long)]
    pub shadow_filter: Option<ShadowFilter>,
    /// Lighting: per-light (the paper's passes) or single-pass (one loop over up to 16 lights).
    #[arg(long)]
    pub lighting: Option<LightingMode>,
    /// G-buffer: paper (two layers; lighting samples the maps) or material-layer (the G-buffer
    /// pass samples the maps into a third layer; lighting reads four textures).
    #[arg(long)]
    pub gbuffer: Option<GBufferLayout>,
    /// Turn screen-space ambient occlusion on (with the scene's parameters, or the defaults).
    #[arg(long, conflicts_with = "no_ssao")]
    pub ssao: bool,
    /// Turn screen-space ambient occlusion off.
    #[arg(long)]
    pub no_ssao: bool,
}

fn parse_bias(s: &str) -> Result<(f32, f32, f32), String> {
    let bad = || format!("{s:?}: write CONSTANT,SLOPE[,NORMAL], e.g. 2,1.5 or 1,1.5,1");
    let parts: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    match parts[..] {
        [c, k] if c.is_finite() && k.is_finite() => Ok((c, k, 0.0)),
        [c, k, n] if c.is_finite() && k.is_finite() && n.is_finite() => Ok((c, k, n)),
        _ => Err(bad()),
    }
}

impl Overrides {
    /// Applies the overrides to `scene`, then checks its settings. Errors name the flag.
    pub fn apply(&self, scene: &mut Scene) -> Result<()> {
        let r = &mut scene.render;
        if let Some(w) = self.width {
            r.width = w;
        }
        if let Some(h) = self.height {
            r.height = h;
        }
        if let Some(e) = self.exposure {
            r.exposure = e;
        }
        if let Some(ev) = self.exposure_ev {
            r.exposure = 2f32.powf(ev);
        }
        if let Some(t) = self.tonemap {
            r.tonemap = t;
        }
        if let Some(a) = self.aa {
            r.aa = a;
        }
        if let Some(m) = self.shading {
            r.shading = m;
        }
        if let Some(e) = &self.environment {
            scene.environment = Some(environment_named(e)?);
        }
        if let Some(g) = self.gamma {
            r.gamma = g;
        }
        if let Some(n) = self.shadow_map_size {
            r.shadow.map_size = n;
        }
        if let Some(c) = self.shadow_cull {
            r.shadow.cull = c;
        }
        if let Some((c, k, n)) = self.shadow_bias {
            r.shadow.bias_constant = c;
            r.shadow.bias_slope = k;
            r.shadow.bias_normal = n;
        }
        if let Some(f) = self.shadow_filter {
            r.shadow.filter = f;
        }
        if let Some(g) = self.gbuffer {
            r.gbuffer = g;
        }
        if let Some(m) = self.lighting {
            r.lighting = m;
        }
        if self.ssao || self.no_ssao {
            r.ssao.enabled = self.ssao;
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
                message: format!("--{}: {message}", what.replace(' ', "-")),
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
        if let Some(t) = self.time.filter(|t| !t.is_finite()) {
            return Err(bad(format!("--time {t}: give a finite number of seconds")));
        }
        Ok(scene)
    }
}
