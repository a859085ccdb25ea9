//! `pbr-gl`: render a scene headless to PNG, or regenerate the default scene's assets.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use pbr_gl::render::Inspect;
use pbr_gl::scene::{LightingMode, OrbitRig, ShadowCull, ShadowFilter};
use pbr_gl::{DeviceChoice, Gamma, HeadlessRenderer, Scene, View};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "pbr-gl",
    version,
    about = "The physically based renderer of Jameson & Sartor (2017), on OpenGL 3.3 core",
    long_about = "The physically based renderer of Jameson & Sartor, \"Physically Based Rendering\" (2017): \
                  a deferred G-buffer, per-light shadow and Cook-Torrance passes added into an HDR \
                  luminance buffer, then tone mapping and gamma. Renders headless through EGL \
                  (no window, no X server). Set RUST_LOG=debug for more detail."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a PNG, headless.
    Render(RenderArgs),
    /// Show a scene in a window, with the original's controls and every pass on a key.
    View(ViewArgs),
    /// Time frames and passes headless (glFinish + wall clock), and print a table.
    Bench(BenchArgs),
    /// Rewrite the default scene's files (meshes, textures, scene.toml) from the generator.
    GenerateAssets {
        /// Folder to write into.
        #[arg(long, default_value = "assets/default")]
        out: PathBuf,
    },
}

/// The scene and what may be changed of it from the command line.
#[derive(clap::Args)]
struct SceneArgs {
    /// Scene file (TOML, see docs/scene-format.md). Without one: the built-in default scene.
    scene: Option<PathBuf>,
    /// Image width in pixels (default: the scene's, 1024).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels (default: the scene's, 1024).
    #[arg(long)]
    height: Option<u32>,
    /// Number of lights in the original's orbiting rig (adds the rig if the scene has none;
    /// 0 removes it).
    #[arg(long)]
    lights: Option<u32>,
    /// Time in seconds: where the orbiting lights are (render: default 0; view: freezes time).
    #[arg(long)]
    time: Option<f32>,
    /// Exposure for tone mapping, 1 − exp(−L·exposure) (default: the scene's, 0.1).
    #[arg(long, allow_negative_numbers = true)]
    exposure: Option<f32>,
    /// Gamma: a number (pow(c, 1/gamma)) or "srgb" for the exact sRGB curve (default: the scene's, 2.2).
    #[arg(long, value_parser = parse_gamma)]
    gamma: Option<Gamma>,
    /// Shadow map side in texels (default: the scene's, 512).
    #[arg(long)]
    shadow_map_size: Option<u32>,
    /// Faces culled by the shadow pass: front (the paper's), back or none.
    #[arg(long, value_parser = ["front", "back", "none"])]
    shadow_cull: Option<String>,
    /// Shadow depth bias as CONSTANT,SLOPE (glPolygonOffset units), e.g. 2,1.5.
    #[arg(long, value_name = "CONSTANT,SLOPE", value_parser = parse_bias)]
    shadow_bias: Option<(f32, f32)>,
    /// Shadow filter: hardware (2x2 comparison) or poisson[:TAPS[:RADIUS]] (e.g. poisson:16:2).
    #[arg(long, value_parser = parse_filter)]
    shadow_filter: Option<ShadowFilter>,
    /// Lighting: per-light (the paper's passes) or single-pass (one loop over up to 16 lights).
    #[arg(long, value_parser = ["per-light", "single-pass"])]
    lighting: Option<String>,
    /// G-buffer: paper (two layers; lighting samples the maps) or material-layer (the G-buffer
    /// pass samples the maps into a third layer; lighting reads four textures).
    #[arg(long, value_parser = ["paper", "material-layer"])]
    gbuffer: Option<String>,
}

fn parse_bias(s: &str) -> Result<(f32, f32), String> {
    let bad = || format!("{s:?}: write CONSTANT,SLOPE, e.g. 2,1.5");
    let (c, k) = s.split_once(',').ok_or_else(bad)?;
    Ok((
        c.trim().parse().map_err(|_| bad())?,
        k.trim().parse().map_err(|_| bad())?,
    ))
}

fn parse_filter(s: &str) -> Result<ShadowFilter, String> {
    let bad = || {
        format!("{s:?}: write hardware, or poisson[:TAPS[:RADIUS]] with TAPS in 1..=32, e.g. poisson:16:2")
    };
    let mut parts = s.split(':');
    match parts.next() {
        Some("hardware") if parts.next().is_none() => Ok(ShadowFilter::Hardware),
        Some("poisson") => {
            let taps: u32 = parts
                .next()
                .map_or(Ok(16), |t| t.parse().map_err(|_| bad()))?;
            let radius: f32 = parts
                .next()
                .map_or(Ok(1.5), |r| r.parse().map_err(|_| bad()))?;
            if !(1..=32).contains(&taps)
                || radius.is_nan()
                || radius <= 0.0
                || parts.next().is_some()
            {
                return Err(bad());
            }
            Ok(ShadowFilter::Poisson { taps, radius })
        }
        _ => Err(bad()),
    }
}

impl SceneArgs {
    fn load(&self) -> Result<Scene> {
        let mut scene = match &self.scene {
            Some(path) => Scene::load(path)?,
            None => Scene::default_scene().context("loading the built-in default scene")?,
        };
        if let Some(w) = self.width {
            scene.render.width = w;
        }
        if let Some(h) = self.height {
            scene.render.height = h;
        }
        for (name, v) in [
            ("--width", scene.render.width),
            ("--height", scene.render.height),
        ] {
            if !(1..=16384).contains(&v) {
                bail!("{name} {v}: give a size in 1..=16384 pixels");
            }
        }
        if let Some(e) = self.exposure {
            if !(e > 0.0 && e.is_finite()) {
                bail!("--exposure {e}: give a number > 0");
            }
            scene.render.exposure = e;
        }
        if let Some(g) = self.gamma {
            scene.render.gamma = g;
        }
        let shadow = &mut scene.render.shadow;
        if let Some(n) = self.shadow_map_size {
            if !(1..=16384).contains(&n) {
                bail!("--shadow-map-size {n}: give a size in 1..=16384 texels");
            }
            shadow.map_size = n;
        }
        if let Some(c) = &self.shadow_cull {
            shadow.cull = match c.as_str() {
                "front" => ShadowCull::Front,
                "back" => ShadowCull::Back,
                _ => ShadowCull::None,
            };
        }
        if let Some((c, k)) = self.shadow_bias {
            shadow.bias_constant = c;
            shadow.bias_slope = k;
        }
        if let Some(f) = self.shadow_filter {
            shadow.filter = f;
        }
        if let Some(g) = &self.gbuffer {
            scene.render.material_layer = g == "material-layer";
        }
        if let Some(m) = &self.lighting {
            scene.render.lighting = if m == "single-pass" {
                LightingMode::SinglePass
            } else {
                LightingMode::PerLight
            };
        }
        if let Some(n) = self.lights {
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
        Ok(scene)
    }
}

/// The teaching view to show.
#[derive(clap::Args)]
struct ViewChoice {
    /// What to show: final, or one pass's buffer — position, normal, uv (G-buffer), albedo,
    /// metalness, roughness (as sampled), shadow and light (of light --light K), luminance
    /// (false colour, log scale, with a legend).
    #[arg(long, default_value = "final", value_parser = clap::builder::PossibleValuesParser::new(Inspect::NAMES))]
    view: String,
    /// The light K (from 0) for --view shadow and --view light.
    #[arg(long, default_value_t = 0)]
    light: usize,
}

impl ViewChoice {
    fn get(&self) -> Inspect {
        Inspect::from_name(&self.view, self.light).expect("clap checked the name")
    }
}

#[derive(clap::Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output PNG (8-bit RGBA, after tone mapping and gamma). Written atomically.
    #[arg(short, long)]
    output: PathBuf,
    /// Also write the luminance buffer before tone mapping (linear RGBA floats) as OpenEXR.
    #[arg(long, value_name = "OUT.exr")]
    hdr: Option<PathBuf>,
    /// EGL device: software (Mesa llvmpipe, reproducible), hardware (a GPU), or auto.
    #[arg(long, value_enum, default_value_t = DeviceChoice::Software)]
    device: DeviceChoice,
    #[command(flatten)]
    view: ViewChoice,
}

#[derive(clap::Args)]
struct ViewArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    view: ViewChoice,
    /// Stop after this many frames (with --screenshot: save the final image first).
    #[arg(long)]
    frames: Option<u32>,
    /// Save the final image here when the viewer stops (PNG, window size).
    #[arg(long, value_name = "OUT.png")]
    screenshot: Option<PathBuf>,
    /// Ask for a new window size at a frame, as WIDTHxHEIGHT@FRAME (e.g. 640x480@10).
    #[arg(long, value_parser = parse_resize)]
    resize: Option<(u32, u32, u32)>,
    /// Read the shaders from DIR (default: shaders/ of the current folder) and reload them
    /// whenever a file changes; a compile error is logged with its file and line, and the
    /// last good shaders keep running.
    #[arg(long, value_name = "DIR", num_args = 0..=1, default_missing_value = "shaders")]
    watch_shaders: Option<PathBuf>,
}

fn parse_resize(s: &str) -> Result<(u32, u32, u32), String> {
    let bad = || format!("{s:?}: write WIDTHxHEIGHT@FRAME, e.g. 640x480@10");
    let (size, frame) = s.split_once('@').ok_or_else(bad)?;
    let (w, h) = size.split_once('x').ok_or_else(bad)?;
    let n = |v: &str| v.trim().parse::<u32>().map_err(|_| bad());
    let (w, h, f) = (n(w)?, n(h)?, n(frame)?);
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(bad());
    }
    Ok((f, w, h))
}

fn view(args: ViewArgs) -> Result<()> {
    if let Some(p) = &args.screenshot {
        check_extension(p, "png", "--screenshot")?;
    }
    let scene = args.scene.load()?;
    let options = pbr_gl::viewer::ViewerOptions {
        frames: args.frames,
        time: args.scene.time,
        screenshot: args.screenshot,
        resize: args.resize,
        view: Some(args.view.get()),
        watch_shaders: args.watch_shaders,
    };
    pbr_gl::viewer::run(scene, options)?;
    Ok(())
}

#[derive(clap::Args)]
struct BenchArgs {
    /// Scene file. Without one: the built-in default scene.
    scene: Option<PathBuf>,
    /// Light counts to measure (the original's orbiting rig), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,5,10,20,50")]
    lights: Vec<u32>,
    /// Square image sizes to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "512,1024")]
    size: Vec<u32>,
    /// Frames per configuration (after one warm-up frame).
    #[arg(long, default_value_t = 11)]
    frames: u32,
    /// Also measure the cost of drawing objects separately (stencil-tested lighting draws):
    /// the same pixels as 1 object and as 36, and a full-screen pass for reference.
    #[arg(long)]
    objects: bool,
    /// EGL device: software (Mesa llvmpipe), hardware (a GPU), or auto.
    #[arg(long, value_enum, default_value_t = DeviceChoice::Software)]
    device: DeviceChoice,
    /// Print CSV instead of a table.
    #[arg(long)]
    csv: bool,
    /// Also write an SVG plot of frame time against lights, a line per size.
    #[arg(long, value_name = "OUT.svg")]
    plot: Option<PathBuf>,
}

fn bench(args: BenchArgs) -> Result<()> {
    use pbr_gl::bench;
    let scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => Scene::default_scene()?,
    };
    if args.frames == 0 || args.size.is_empty() || args.lights.is_empty() {
        bail!("give at least one size, one light count and one frame");
    }
    if let Some(p) = &args.plot {
        check_extension(p, "svg", "--plot")?;
    }
    let mut hr = HeadlessRenderer::new(args.device)?;
    let ctx = format!("{} ({})", hr.context().renderer, hr.context().device);
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let gpu = hr.renderer().upload(&scene)?;
    let configs: Vec<(u32, u32)> = args
        .size
        .iter()
        .flat_map(|&s| args.lights.iter().map(move |&l| (s, l)))
        .collect();
    let progress =
        indicatif::ProgressBar::new(configs.len() as u64 * 4 + if args.objects { 4 } else { 0 });
    progress.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}")
            .expect("a valid template"),
    );
    let mut rows = Vec::new();
    for &(size, lights) in &configs {
        progress.set_message(format!("{size}² with {lights} lights"));
        let view = bench::view_with(&scene, size, lights);
        let row = bench::measure(hr.renderer(), &gpu, &view, args.frames)?;
        progress.inc(1);
        hr.renderer().set_floor(true);
        let floor = bench::measure(hr.renderer(), &gpu, &view, args.frames);
        hr.renderer().set_floor(false);
        progress.inc(1);
        let mut looped = view.clone();
        looped.settings.lighting = LightingMode::SinglePass;
        let single = bench::measure(hr.renderer(), &gpu, &looped, args.frames)?;
        progress.inc(1);
        let mut layered = view.clone();
        layered.settings.material_layer = true;
        let layer = bench::measure(hr.renderer(), &gpu, &layered, args.frames)?;
        progress.inc(1);
        rows.push((row, floor?, single, layer));
    }
    let mut objects = None;
    if args.objects {
        let size = args.size[0];
        let lights = 5;
        let mut per_light = |scene: &Scene, scissor: bool| -> Result<f64> {
            hr.renderer().set_object_scissor(scissor);
            let gpu = hr.renderer().upload(scene)?;
            let view = bench::view_with(scene, size, lights);
            let ms = bench::measure(hr.renderer(), &gpu, &view, args.frames)?
                .lighting
                .median
                / lights as f64;
            progress.inc(1);
            Ok(ms)
        };
        let full = per_light(&bench::tiles_scene(1, 1.0, false), true)?;
        let one = per_light(&bench::tiles_scene(6, 0.4, false), true)?;
        let many = per_light(&bench::tiles_scene(6, 0.4, true), true)?;
        let unscissored = per_light(&bench::tiles_scene(6, 0.4, true), false);
        hr.renderer().set_object_scissor(true);
        objects = Some((size, full, one, many, unscissored?));
    }
    progress.finish_and_clear();

    if args.csv {
        println!("size,lights,frame_ms,frame_min,frame_max,gbuffer_ms,ambient_ms,shadow_ms,lighting_ms,tonemap_ms,floor_lighting_ms,lighting_over_floor,single_pass_frame_ms,single_pass_shadow_ms,single_pass_lighting_ms,material_layer_frame_ms,material_layer_gbuffer_ms,material_layer_lighting_ms");
        for (r, f, sp, ml) in &rows {
            println!(
                "{},{},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}",
                r.size,
                r.lights,
                r.frame.median,
                r.frame.min,
                r.frame.max,
                r.gbuffer.median,
                r.ambient.median,
                r.shadow.median,
                r.lighting.median,
                r.tonemap.median,
                f.lighting.median,
                r.lighting.median / f.lighting.median,
                sp.frame.median,
                sp.shadow.median,
                sp.lighting.median,
                ml.frame.median,
                ml.gbuffer.median,
                ml.lighting.median
            );
        }
    } else {
        println!(
            "# pbr-gl bench: {ctx}, {cores} CPU threads, {} frames each",
            args.frames
        );
        println!("# times in ms, median [min-max]; \"floor\": the same passes reading the same textures without the shading math");
        println!("| size | lights | frame | G-buffer | ambient | shadow | lighting | tone map | floor (lighting) | lighting / floor |");
        println!("|---|---|---|---|---|---|---|---|---|---|");
        let f = |s: bench::Stat| format!("{:.2} [{:.2}-{:.2}]", s.median, s.min, s.max);
        for (r, fl, _, _) in &rows {
            println!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.2} |",
                r.size,
                r.lights,
                f(r.frame),
                f(r.gbuffer),
                f(r.ambient),
                f(r.shadow),
                f(r.lighting),
                f(r.tonemap),
                fl.lighting.median,
                r.lighting.median / fl.lighting.median
            );
        }
        println!();
        println!("# the paper's per-light passes against the single-pass loop (same luminance), medians in ms");
        println!("| size | lights | per-light frame | single-pass frame | frame speed-up | per-light lighting | single-pass lighting | lighting speed-up |");
        println!("|---|---|---|---|---|---|---|---|");
        for (r, _, sp, _) in &rows {
            println!(
                "| {} | {} | {:.2} | {:.2} | {:.2}x | {:.2} | {:.2} | {:.2}x |",
                r.size,
                r.lights,
                r.frame.median,
                sp.frame.median,
                r.frame.median / sp.frame.median,
                r.lighting.median,
                sp.lighting.median,
                r.lighting.median / sp.lighting.median
            );
        }
        println!();
        println!("# the paper's two G-buffer layers against the material layer (maps sampled once, by the G-buffer pass), medians in ms");
        println!("| size | lights | paper frame | material-layer frame | paper G-buffer | material-layer G-buffer | paper lighting | material-layer lighting | lighting speed-up |");
        println!("|---|---|---|---|---|---|---|---|---|");
        for (r, _, _, ml) in &rows {
            println!(
                "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2}x |",
                r.size,
                r.lights,
                r.frame.median,
                ml.frame.median,
                r.gbuffer.median,
                ml.gbuffer.median,
                r.lighting.median,
                ml.lighting.median,
                r.lighting.median / ml.lighting.median
            );
        }
        println!();
        for &size in &args.size {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|(r, _, _, _)| r.size == size)
                .map(|(r, _, _, _)| (r.lights as f64, r.frame.median))
                .collect();
            println!("per-light slope at {size}²: {:.2} ms per light (least squares over the frame medians)", bench::slope(&pts));
        }
    }
    if let Some((size, full, one, many, unscissored)) = objects {
        println!();
        println!("# objects at {size}², lighting ms per light (median):");
        println!("| scene | ms | vs one object |");
        println!("|---|---|---|");
        println!("| full screen, 1 object | {full:.2} | |");
        println!("| 40% covered, 1 object of 36 tiles | {one:.2} | 1.00 |");
        println!(
            "| 40% covered, 36 objects, stencil + scissor (the default) | {many:.2} | {:.2} |",
            many / one
        );
        println!(
            "| 40% covered, 36 objects, stencil only (no scissor) | {unscissored:.2} | {:.2} |",
            unscissored / one
        );
        println!(
            "| 40% covered, 36 objects, each drawn over the full screen (no stencil: estimated 36 x full) | {:.2} | {:.2} |",
            36.0 * full,
            36.0 * full / one
        );
        println!(
            "40% coverage: shading time falls by {:.0}% against the full screen (ideal 60%)",
            100.0 * (1.0 - one / full)
        );
    }
    if let Some(p) = &args.plot {
        let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for &size in &args.size {
            let of = |single: bool| {
                rows.iter()
                    .filter(|(r, _, _, _)| r.size == size)
                    .map(|(r, _, sp, _)| {
                        (
                            r.lights as f64,
                            if single {
                                sp.frame.median
                            } else {
                                r.frame.median
                            },
                        )
                    })
                    .collect()
            };
            series.push((format!("{size}², per light"), of(false)));
            series.push((format!("{size}², single pass"), of(true)));
        }
        let svg = bench::svg_plot(
            &format!("pbr-gl frame time, {ctx}"),
            "lights",
            "frame time (ms, median)",
            &series,
        );
        pbr_gl::output::write_atomic(p, svg.as_bytes())?;
        log::info!("wrote {}", p.display());
    }
    Ok(())
}

fn parse_gamma(s: &str) -> Result<Gamma, String> {
    if s.eq_ignore_ascii_case("srgb") {
        return Ok(Gamma::Srgb);
    }
    match s.parse::<f32>() {
        Ok(g) if g > 0.0 && g.is_finite() => Ok(Gamma::Power(g)),
        _ => Err(format!(
            "{s:?} is not a gamma: give a number > 0 such as 2.2, or \"srgb\""
        )),
    }
}

fn check_extension(path: &Path, ext: &str, flag: &str) -> Result<()> {
    let ok = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext));
    if !ok {
        bail!(
            "{flag} {}: the file name must end in .{ext}",
            path.display()
        );
    }
    Ok(())
}

fn render(args: RenderArgs) -> Result<()> {
    check_extension(&args.output, "png", "--output")?;
    if let Some(h) = &args.hdr {
        check_extension(h, "exr", "--hdr")?;
    }
    let scene = args.scene.load()?;
    let what = args.view.get();
    let mut renderer = HeadlessRenderer::new(args.device)?;
    let gpu = renderer.renderer().upload(&scene)?;
    let view = View::of(&scene, args.scene.time.unwrap_or(0.0));
    let frame = renderer.renderer().render(&gpu, &view)?;
    if what == Inspect::Final {
        pbr_gl::output::write_png(&args.output, &frame.image)?;
    } else {
        let shown = renderer.renderer().inspect(&gpu, &view, what)?;
        log::info!("{}", shown.caption);
        pbr_gl::output::write_png(&args.output, &shown.image)?;
    }
    log::info!(
        "wrote {} ({}x{})",
        args.output.display(),
        scene.render.width,
        scene.render.height
    );
    if let Some(h) = &args.hdr {
        pbr_gl::output::write_exr(h, &frame.luminance)?;
        log::info!("wrote {}", h.display());
    }
    Ok(())
}

fn main() {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("pbr_gl=info,pbr-gl=info"),
    )
    .format_timestamp(None)
    .init();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => e.exit(), // --help, --version
        Err(e) => {
            // One paragraph, like every other error of this program.
            let text = e.render().to_string();
            let text = text.trim_start_matches("error: ");
            let joined: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect();
            eprintln!("error: {}", joined.join(" "));
            std::process::exit(2);
        }
    };
    let result = match cli.command {
        Command::Render(args) => render(args),
        Command::Bench(args) => bench(args),
        Command::View(args) => view(args),
        Command::GenerateAssets { out } => pbr_gl::assets::write_default_scene(&out)
            .with_context(|| format!("writing the default scene into {}", out.display())),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
