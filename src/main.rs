//! `pbr-gl`: render a scene headless to PNG, or regenerate the default scene's assets.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use pbr_gl::render::{ssao::SsaoSettings, Inspect};
use pbr_gl::{DeviceChoice, HeadlessRenderer, Scene, View};
use std::path::PathBuf;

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
    /// Draw a figure: `consistency` (the paper's claim, PBR and Phong under five light colours)
    /// or `tonemap` (every tone mapper on a luminance ramp from 0.001 to 1000).
    Figure {
        /// Which figure: consistency or tonemap.
        figure: pbr_gl::figure::Figure,
        /// Scene file (default: the built-in default scene).
        scene: Option<PathBuf>,
        /// Output PNG.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Rewrite the default scene's files (meshes, textures, scene.toml) from the generator.
    GenerateAssets {
        /// Folder to write into.
        #[arg(long, default_value = "assets/default")]
        out: PathBuf,
    },
}

/// The teaching view to show.
#[derive(clap::Args)]
struct ViewChoice {
    /// What to show: final, or one pass's buffer (`pbr-gl render --help` lists them all).
    #[arg(long, default_value = "final", value_parser = clap::builder::PossibleValuesParser::new(Inspect::names()), long_help = format!("What to show: {}.", Inspect::help()))]
    view: String,
    /// The light K (from 0) for per-light views (shadow, light).
    #[arg(long, default_value_t = 0)]
    light: usize,
}

impl ViewChoice {
    fn get(&self) -> Inspect {
        Inspect::named(&self.view)
            .expect("clap checked the name")
            .of_light(self.light)
    }
}

#[derive(clap::Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: pbr_gl::scene::SceneChoice,
    /// Output PNG (8-bit RGBA, after tone mapping and gamma). Written atomically.
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    extra: pbr_gl::output::ExtraFiles,
    /// EGL device: software (Mesa llvmpipe, reproducible), hardware (a GPU), or auto.
    #[arg(long, default_value_t = DeviceChoice::Software)]
    device: DeviceChoice,
    #[command(flatten)]
    view: ViewChoice,
}

#[derive(clap::Args)]
struct ViewArgs {
    #[command(flatten)]
    scene: pbr_gl::scene::SceneChoice,
    #[command(flatten)]
    view: ViewChoice,
    /// Stop after this many frames (with --screenshot: save the final image first).
    #[arg(long)]
    frames: Option<u32>,
    /// Save the final image here when the viewer stops (PNG, window size).
    #[arg(long, value_name = "OUT.png")]
    screenshot: Option<PathBuf>,
    /// Ask for a new window size at a frame, as WIDTHxHEIGHT@FRAME (e.g. 640x480@10).
    #[arg(long, value_parser = pbr_gl::viewer::parse_resize)]
    resize: Option<(u32, u32, u32)>,
    /// Read the shaders from DIR (default: shaders/ of the current folder) and reload them
    /// whenever a file changes; a compile error is logged with its file and line, and the
    /// last good shaders keep running.
    #[arg(long, value_name = "DIR", num_args = 0..=1, default_missing_value = "shaders")]
    watch_shaders: Option<PathBuf>,
    /// Soak run (with --frames): resize every 100 frames, reload shaders every 1,000, log growth.
    #[arg(long)]
    soak: bool,
    /// Open with the panel (`u`): materials, lights, passes, timings.
    #[arg(long)]
    ui: bool,
}

fn view(args: ViewArgs) -> Result<()> {
    if let Some(p) = &args.screenshot {
        pbr_gl::output::check_extension(p, "png", "--screenshot")?;
    }
    let scene = args.scene.load()?;
    let options = pbr_gl::viewer::ViewerOptions {
        frames: args.frames,
        time: args.scene.time,
        screenshot: args.screenshot,
        resize: args.resize,
        view: Some(args.view.get()),
        watch_shaders: args.watch_shaders,
        soak: args.soak,
        ui: args.ui,
    };
    pbr_gl::viewer::run(scene, options)?;
    Ok(())
}

#[derive(clap::Args)]
struct BenchArgs {
    /// Scene file. Without one: the built-in default scene.
    scene: Option<PathBuf>,
    /// Light counts to measure (the original's orbiting rig), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,5,10,20,50", allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(0..=pbr_gl::scene::MAX_LIGHTS as i64))]
    lights: Vec<u32>,
    /// Square image sizes to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "512,1024", allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=pbr_gl::scene::MAX_SIZE as i64))]
    size: Vec<u32>,
    /// Frames per configuration (after one warm-up frame), 1..=10000.
    #[arg(long, default_value_t = 11, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    frames: u32,
    /// Also measure the cost of drawing objects separately (stencil-tested lighting draws):
    /// the same pixels as 1 object and as 36, and a full-screen pass for reference.
    #[arg(long)]
    objects: bool,
    /// EGL device: software (Mesa llvmpipe), hardware (a GPU), or auto.
    #[arg(long, default_value_t = DeviceChoice::Software)]
    device: DeviceChoice,
    /// Print CSV instead of a table.
    #[arg(long)]
    csv: bool,
    /// Also write an SVG plot of frame time against lights, a line per size.
    #[arg(long, value_name = "OUT.svg")]
    plot: Option<PathBuf>,
    /// Turn screen-space ambient occlusion on (to measure its pass).
    #[arg(long)]
    ssao: bool,
    /// The rig's lights as spot lights aimed at the scene's centre (three-d's peer draws these).
    #[arg(long)]
    spots: bool,
    /// Instead of the table: N renders (1..=100000) of different 256² scenes through one
    /// reused renderer (upload + frame + read-back each), the screenshot-test use.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    screenshots: Option<u32>,
    /// Antialiasing to measure: fxaa (in the tonemap column), ssaa2/4/8 (every pass) or msaa4.
    #[arg(long)]
    aa: Option<pbr_gl::scene::Antialiasing>,
    /// Light the scene by an environment (studio, sky or a .hdr/.exr map): its precomputation
    /// is timed, and its pass gets a column.
    #[arg(long, value_name = "studio|sky|FILE")]
    environment: Option<String>,
}

fn bench(args: BenchArgs) -> Result<()> {
    let mut scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => Scene::default_scene()?,
    };
    scene.render.pass_mut::<SsaoSettings>().enabled |= args.ssao;
    scene.render.aa = args.aa.unwrap_or(scene.render.aa);
    if let Some(p) = &args.plot {
        pbr_gl::output::check_extension(p, "svg", "--plot")?;
    }
    let mut hr = HeadlessRenderer::new(args.device)?;
    let ctx = format!("{} ({})", hr.context().renderer, hr.context().device);
    if let Some(n) = args.screenshots {
        let (stat, mean) = pbr_gl::bench::screenshots(hr.renderer(), n, 256)?;
        println!("{n} renders of different 256² scenes on {ctx}: mean {mean:.1} ms, median {:.1} [{:.1}-{:.1}]", stat.median, stat.min, stat.max);
        return Ok(());
    }
    if let Some(e) = &args.environment {
        let line = pbr_gl::bench::add_environment(hr.renderer(), &mut scene, e)?;
        println!("{line}");
    }
    let options = pbr_gl::bench::BenchOptions {
        lights: args.lights,
        sizes: args.size,
        frames: args.frames,
        objects: args.objects,
        spots: args.spots,
    };
    let report = pbr_gl::bench::run_with_bar(hr.renderer(), ctx, &scene, &options)?;
    if args.csv {
        print!("{}", report.csv());
    } else {
        print!("{}", report.markdown());
    }
    if let Some(p) = &args.plot {
        pbr_gl::output::write_atomic(p, report.svg().as_bytes())?;
        log::info!("wrote {}", p.display());
    }
    Ok(())
}

fn render(args: RenderArgs) -> Result<()> {
    let extra = &args.extra;
    pbr_gl::output::check_extension(&args.output, "png", "--output")?;
    extra.check()?;
    let (renderer, scene) = HeadlessRenderer::new_alongside(args.device, || args.scene.load());
    // A scene's error first, as it names a line; then an output that would overwrite an input.
    let (scene, mut renderer) = (scene?, renderer?);
    let (png, scene_file) = (&args.output, args.scene.scene.as_deref());
    pbr_gl::output::refuse_overwriting_inputs(&scene, scene_file, png, extra)?;
    let what = args.view.get();
    let gpu = renderer.renderer().upload(&scene)?;
    let view = View::of(&scene, args.scene.time.unwrap_or(0.0));
    // The float luminance is read back only when --hdr writes it.
    let (mut image, luminance) = match &extra.hdr {
        Some(_) => {
            let frame = renderer.renderer().render(&gpu, &view)?;
            (frame.image, Some(frame.luminance))
        }
        None => (renderer.renderer().render_image(&gpu, &view)?, None),
    };
    if what != Inspect::FINAL {
        let shown = renderer.renderer().inspect(&gpu, &view, what)?;
        log::info!("{}", shown.caption);
        image = shown.image;
    }
    let frame = pbr_gl::output::Rendered::of(png, &image, luminance.as_ref(), &scene);
    let written =
        pbr_gl::output::write_frame_outputs(renderer.renderer(), &gpu, &view, frame, extra);
    Ok(written?)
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
        Command::Figure {
            figure,
            scene,
            output,
        } => pbr_gl::figure::write(figure, scene.as_deref(), &output).map_err(Into::into),
        Command::GenerateAssets { out } => pbr_gl::assets::write_default_scene(&out)
            .with_context(|| format!("writing the default scene into {}", out.display())),
    };
    if let Err(e) = result {
        // The chain, leaving out causes the message already says (a read error names its
        // OS error itself).
        let mut text = e.to_string();
        for cause in e.chain().skip(1) {
            let c = cause.to_string();
            if !text.contains(&c) {
                text = format!("{text}: {c}");
            }
        }
        eprintln!("error: {text}");
        std::process::exit(1);
    }
}
