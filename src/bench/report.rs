//! `pbr-gl bench` as a library call: [`run`] measures, [`Report`] prints it as markdown, CSV or
//! an SVG plot. The per-pass columns are the passes' own names ([`crate::render::PASSES`]).

use super::{measure, slope, svg_plot, tiles_scene, view_with, Row};
use crate::error::{Error, Result};
use crate::render::{GpuScene, Renderer};
use crate::scene::{GBufferLayout, LightingMode, Scene};
use std::fmt::Write as _;

/// What to measure.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Light counts (the original's orbiting rig).
    pub lights: Vec<u32>,
    /// Square image sizes.
    pub sizes: Vec<u32>,
    /// Frames per configuration, after one warm-up frame.
    pub frames: u32,
    /// Also measure the cost of drawing objects separately.
    pub objects: bool,
    /// The rig's lights as spot lights aimed at the scene's centre ([`super::view_with`]).
    pub spots: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            lights: vec![1, 5, 10, 20, 50],
            sizes: vec![512, 1024],
            frames: 11,
            objects: false,
            spots: false,
        }
    }
}

/// One configuration in every mode.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The paper's frame (the scene's own settings).
    pub paper: Row,
    /// The same with the bench's floor in place of the lighting math.
    pub floor: Row,
    /// The single-pass lighting mode.
    pub single_pass: Row,
    /// The material-layer G-buffer.
    pub material_layer: Row,
    /// The single-pass mode with the shadow maps reused (static shadows: nothing moved); every
    /// other row draws every map every frame, as three-d's frame does.
    pub static_shadows: Row,
    /// The default lighting mode (`auto`: the paper's pass for one light, the loop for more),
    /// each frame drawn in separate passes.
    pub auto: Row,
    /// The same frames drawn for their 8-bit image alone: fused (one draw of ambient, lights,
    /// tone map and gamma) where they can be, and then forward for few lights (the default).
    pub fused: Row,
    /// As `fused`, never forward: the fused draw over the G-buffer.
    pub fused_deferred: Row,
}

/// The `--objects` experiment: lighting ms per light.
#[derive(Clone, Copy, Debug)]
pub struct ObjectsReport {
    /// Image side.
    pub size: u32,
    /// A full-screen floor, one object.
    pub full: f64,
    /// 40% covered, one object of 36 tiles.
    pub one: f64,
    /// 40% covered, 36 objects (stencil + scissor).
    pub many: f64,
    /// 40% covered, 36 objects, no scissor.
    pub unscissored: f64,
    /// 40% covered, 400 objects: past the stencil's 255, drawn with the material layer.
    pub past_stencil: f64,
    /// The G-buffer pass, ms: one object of 36 tiles, 36 objects, 400 objects.
    pub gbuffer: [f64; 3],
}

/// A bench run's figures.
#[derive(Clone, Debug)]
pub struct Report {
    /// The GL renderer and EGL device.
    pub context: String,
    /// CPU threads of the machine.
    pub cores: usize,
    /// Frames per configuration.
    pub frames: u32,
    /// Every (size, lights) configuration.
    pub rows: Vec<Comparison>,
    /// The objects experiment, if asked for.
    pub objects: Option<ObjectsReport>,
    /// The rig's lights were spot lights ([`BenchOptions::spots`]).
    pub spots: bool,
}

/// As [`run`], with a progress bar on the terminal.
pub fn run_with_bar(
    renderer: &mut Renderer,
    context: String,
    scene: &Scene,
    options: &BenchOptions,
) -> Result<Report> {
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}")
            .expect("a valid template"),
    );
    let report = run(renderer, context, scene, options, &mut |step, total| {
        if step.is_empty() {
            bar.set_length(total);
        } else {
            bar.inc(1);
            bar.set_message(step.to_string());
        }
    });
    bar.finish_and_clear();
    report
}

/// Measures `scene` with the options; `progress` hears each step's name as it starts, and
/// the count of steps first (as `""`, with the total in the second argument).
pub fn run(
    renderer: &mut Renderer,
    context: String,
    scene: &Scene,
    options: &BenchOptions,
    progress: &mut dyn FnMut(&str, u64),
) -> Result<Report> {
    // Every map drawn every frame (the comparison with three-d stays fair), except in the
    // static-shadows row.
    renderer.set_shadow_reuse(false);
    if options.frames == 0 || options.sizes.is_empty() || options.lights.is_empty() {
        return Err(Error::Invalid {
            what: "bench",
            message: "give at least one size, one light count and one frame".into(),
        });
    }
    // The largest size must fit the memory budget before anything is allocated.
    if let Some(&side) = options.sizes.iter().max() {
        let mut biggest = scene.clone();
        biggest.render.width = side;
        biggest.render.height = side;
        biggest.render.validate()?;
        crate::scene::budget::check_scene(&biggest).map_err(|e| Error::Invalid {
            what: "bench",
            message: format!("--size {side}: {e}"),
        })?;
    }
    let gpu = renderer.upload(scene)?;
    let configs: Vec<(u32, u32)> = options
        .sizes
        .iter()
        .flat_map(|&s| options.lights.iter().map(move |&l| (s, l)))
        .collect();
    progress("", configs.len() as u64 + options.objects as u64);
    let mut rows = Vec::new();
    for &(size, lights) in &configs {
        progress(&format!("{size}² with {lights} lights"), 0);
        rows.push(compare_modes(
            renderer,
            &gpu,
            scene,
            (size, lights, options.spots),
            options.frames,
        )?);
    }
    let objects = if options.objects {
        progress("objects", 0);
        Some(objects(renderer, options.sizes[0], options.frames)?)
    } else {
        None
    };
    Ok(Report {
        context,
        cores: std::thread::available_parallelism().map_or(0, |n| n.get()),
        frames: options.frames,
        rows,
        objects,
        spots: options.spots,
    })
}

fn compare_modes(
    renderer: &mut Renderer,
    gpu: &GpuScene,
    scene: &Scene,
    (size, lights, spots): (u32, u32, bool),
    frames: u32,
) -> Result<Comparison> {
    let mut view = view_with(scene, size, lights, spots);
    view.settings.lighting = LightingMode::PerLight;
    let paper = measure(renderer, gpu, &view, frames)?;
    renderer.set_floor(true);
    let floor = measure(renderer, gpu, &view, frames);
    renderer.set_floor(false);
    let mut looped = view.clone();
    looped.settings.lighting = LightingMode::SinglePass;
    let single_pass = measure(renderer, gpu, &looped, frames)?;
    let mut layered = view.clone();
    layered.settings.gbuffer = GBufferLayout::MaterialLayer;
    let material_layer = measure(renderer, gpu, &layered, frames)?;
    renderer.set_shadow_reuse(true);
    let static_shadows = measure(renderer, gpu, &looped, frames);
    renderer.set_shadow_reuse(false);
    let mut auto_view = view.clone();
    auto_view.settings.lighting = LightingMode::Auto;
    let auto = measure(renderer, gpu, &auto_view, frames)?;
    let fused = super::measure_for_image(renderer, gpu, &auto_view, frames)?;
    renderer.set_forward(false);
    let fused_deferred = super::measure_for_image(renderer, gpu, &auto_view, frames);
    renderer.set_forward(true);
    Ok(Comparison {
        fused_deferred: fused_deferred?,
        paper,
        floor: floor?,
        single_pass,
        material_layer,
        static_shadows: static_shadows?,
        auto,
        fused,
    })
}

fn objects(renderer: &mut Renderer, size: u32, frames: u32) -> Result<ObjectsReport> {
    let lights = 5;
    let mut gbuffer = [0.0; 3];
    let mut per_light = |scene: &Scene, scissor: bool, slot: Option<usize>| -> Result<f64> {
        renderer.set_object_scissor(scissor);
        let gpu = renderer.upload(scene)?;
        let view = view_with(scene, size, lights, false);
        let row = measure(renderer, &gpu, &view, frames);
        renderer.set_object_scissor(true);
        let row = row?;
        if let Some(i) = slot {
            gbuffer[i] = row.pass("gbuffer").median;
        }
        Ok(row.pass("lighting").median / lights as f64)
    };
    let full = per_light(&tiles_scene(1, 1.0, false), true, None)?;
    let one = per_light(&tiles_scene(6, 0.4, false), true, Some(0))?;
    let many = per_light(&tiles_scene(6, 0.4, true), true, Some(1))?;
    let unscissored = per_light(&tiles_scene(6, 0.4, true), false, None)?;
    let past_stencil = per_light(&tiles_scene(20, 0.4, true), true, Some(2))?;
    Ok(ObjectsReport {
        size,
        full,
        one,
        many,
        unscissored,
        past_stencil,
        gbuffer,
    })
}

impl Report {
    /// The pass columns, in frame order.
    fn pass_names(&self) -> Vec<&'static str> {
        self.rows
            .first()
            .map(|c| c.paper.passes.iter().map(|(n, _)| *n).collect())
            .unwrap_or_default()
    }

    /// CSV: one line per configuration, the paper's passes then the other modes.
    pub fn csv(&self) -> String {
        let mut s = String::from("size,lights,frame_ms,frame_min,frame_max");
        for n in self.pass_names() {
            let _ = write!(s, ",{n}_ms");
        }
        s.push_str(",floor_lighting_ms,lighting_over_floor,single_pass_frame_ms,single_pass_shadow_ms,single_pass_lighting_ms,material_layer_frame_ms,material_layer_gbuffer_ms,material_layer_lighting_ms,static_shadows_frame_ms,auto_frame_ms,fused_frame_ms,fused_deferred_frame_ms\n");
        for c in &self.rows {
            let r = &c.paper;
            let _ = write!(
                s,
                "{},{},{:.3},{:.3},{:.3}",
                r.size, r.lights, r.frame.median, r.frame.min, r.frame.max
            );
            for (_, st) in &r.passes {
                let _ = write!(s, ",{:.3}", st.median);
            }
            let (fl, sp, ml) = (&c.floor, &c.single_pass, &c.material_layer);
            let _ = writeln!(
                s,
                ",{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}",
                fl.pass("lighting").median,
                r.pass("lighting").median / fl.pass("lighting").median,
                sp.frame.median,
                sp.pass("shadow").median,
                sp.pass("lighting").median,
                ml.frame.median,
                ml.pass("gbuffer").median,
                ml.pass("lighting").median,
                c.static_shadows.frame.median,
                c.auto.frame.median,
                c.fused.frame.median,
                c.fused_deferred.frame.median
            );
        }
        s
    }

    /// Markdown tables: every pass, then the paper's frame against each faster mode, the
    /// per-light slope, and the objects experiment.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "# pbr-gl bench: {}, {} CPU threads, {} frames each, the rig's lights as {}\n",
            self.context,
            self.cores,
            self.frames,
            if self.spots {
                "spot lights aimed at the scene's centre"
            } else {
                "point lights"
            }
        );
        s.push_str("# times in ms, median [min-max]; \"floor\": the same passes reading the same textures without the shading math\n");
        let names = self.pass_names();
        let _ = writeln!(
            s,
            "| size | lights | frame | {} | floor (lighting) | lighting / floor |",
            names.join(" | ")
        );
        let _ = writeln!(s, "|---|---|---|{}---|---|", "---|".repeat(names.len()));
        let f = |st: super::Stat| format!("{:.2} [{:.2}-{:.2}]", st.median, st.min, st.max);
        for c in &self.rows {
            let r = &c.paper;
            let passes: Vec<String> = r.passes.iter().map(|(_, st)| f(*st)).collect();
            let floor = c.floor.pass("lighting").median;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {floor:.2} | {:.2} |",
                r.size,
                r.lights,
                f(r.frame),
                passes.join(" | "),
                r.pass("lighting").median / floor
            );
        }
        self.mode_tables(&mut s);
        if let Some(o) = &self.objects {
            objects_table(&mut s, o);
        }
        s
    }

    fn mode_tables(&self, s: &mut String) {
        s.push_str("\n# the paper's per-light passes against the single-pass loop (same luminance), medians in ms\n");
        s.push_str("| size | lights | per-light frame | single-pass frame | frame speed-up | per-light lighting | single-pass lighting | lighting speed-up |\n|---|---|---|---|---|---|---|---|\n");
        for c in &self.rows {
            let (r, sp) = (&c.paper, &c.single_pass);
            let (rl, sl) = (r.pass("lighting").median, sp.pass("lighting").median);
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {:.2} | {:.2}x | {rl:.2} | {sl:.2} | {:.2}x |",
                r.size,
                r.lights,
                r.frame.median,
                sp.frame.median,
                r.frame.median / sp.frame.median,
                rl / sl
            );
        }
        s.push_str("\n# static shadows: the single-pass frame drawing every shadow map against reusing them (nothing moved), medians in ms\n");
        s.push_str(
            "| size | lights | every map drawn | maps reused | speed-up |\n|---|---|---|---|---|\n",
        );
        for c in &self.rows {
            let (sp, st) = (&c.single_pass, &c.static_shadows);
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {:.2} | {:.2}x |",
                sp.size,
                sp.lights,
                sp.frame.median,
                st.frame.median,
                sp.frame.median / st.frame.median
            );
        }
        s.push_str("\n# the fused frame: the default mode (auto) in separate passes against one draw of ambient + lights + tone map + gamma into the 8-bit target (the same bytes) over the G-buffer, and the default (that draw forward, from the objects' own triangles, no G-buffer, for at most FORWARD_LIGHTS lights), medians in ms\n");
        s.push_str(
            "| size | lights | separate passes | fused | fused, forward where it may | fused / separate | default / separate |\n|---|---|---|---|---|---|---|\n",
        );
        for c in &self.rows {
            let (a, d, f) = (&c.auto, &c.fused_deferred, &c.fused);
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2}x | {:.2}x |",
                a.size,
                a.lights,
                a.frame.median,
                d.frame.median,
                f.frame.median,
                a.frame.median / d.frame.median,
                a.frame.median / f.frame.median
            );
        }
        s.push_str("\n# the paper's two G-buffer layers against the material layer (maps sampled once, by the G-buffer pass), medians in ms\n");
        s.push_str("| size | lights | paper frame | material-layer frame | paper G-buffer | material-layer G-buffer | paper lighting | material-layer lighting | lighting speed-up |\n|---|---|---|---|---|---|---|---|---|\n");
        for c in &self.rows {
            let (r, ml) = (&c.paper, &c.material_layer);
            let (rl, mll) = (r.pass("lighting").median, ml.pass("lighting").median);
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {rl:.2} | {mll:.2} | {:.2}x |",
                r.size,
                r.lights,
                r.frame.median,
                ml.frame.median,
                r.pass("gbuffer").median,
                ml.pass("gbuffer").median,
                rl / mll
            );
        }
        s.push('\n');
        let mut sizes: Vec<u32> = self.rows.iter().map(|c| c.paper.size).collect();
        sizes.dedup();
        for size in sizes {
            let pts: Vec<(f64, f64)> = self
                .rows
                .iter()
                .filter(|c| c.paper.size == size)
                .map(|c| (c.paper.lights as f64, c.paper.frame.median))
                .collect();
            let _ = writeln!(
                s,
                "per-light slope at {size}²: {:.2} ms per light (least squares over the frame medians)",
                slope(&pts)
            );
        }
    }

    /// An SVG plot of frame time against lights: per size, the paper's frame and the single pass.
    pub fn svg(&self) -> String {
        let mut sizes: Vec<u32> = self.rows.iter().map(|c| c.paper.size).collect();
        sizes.dedup();
        let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for size in sizes {
            let of = |pick: fn(&Comparison) -> &Row| {
                self.rows
                    .iter()
                    .filter(|c| c.paper.size == size)
                    .map(|c| (c.paper.lights as f64, pick(c).frame.median))
                    .collect()
            };
            series.push((format!("{size}², per light"), of(|c| &c.paper)));
            series.push((format!("{size}², single pass"), of(|c| &c.single_pass)));
        }
        svg_plot(
            &format!("pbr-gl frame time, {}", self.context),
            "lights",
            "frame time (ms, median)",
            &series,
        )
    }
}

fn objects_table(s: &mut String, o: &ObjectsReport) {
    let _ = writeln!(
        s,
        "\n# objects at {}², lighting ms per light (median):",
        o.size
    );
    s.push_str("| scene | ms | vs one object |\n|---|---|---|\n");
    let _ = writeln!(s, "| full screen, 1 object | {:.2} | |", o.full);
    let _ = writeln!(
        s,
        "| 40% covered, 1 object of 36 tiles | {:.2} | 1.00 |",
        o.one
    );
    let _ = writeln!(
        s,
        "| 40% covered, 36 objects, stencil + scissor (the default) | {:.2} | {:.2} |",
        o.many,
        o.many / o.one
    );
    let _ = writeln!(
        s,
        "| 40% covered, 36 objects, stencil only (no scissor) | {:.2} | {:.2} |",
        o.unscissored,
        o.unscissored / o.one
    );
    let _ = writeln!(
        s,
        "| 40% covered, 36 objects, each drawn over the full screen (no stencil: estimated 36 x full) | {:.2} | {:.2} |",
        36.0 * o.full,
        36.0 * o.full / o.one
    );
    let _ = writeln!(
        s,
        "| 40% covered, 400 objects (past the stencil's 255: material layer, one draw) | {:.2} | {:.2} |",
        o.past_stencil,
        o.past_stencil / o.one
    );
    let _ = writeln!(
        s,
        "40% coverage: shading time falls by {:.0}% against the full screen (ideal 60%)",
        100.0 * (1.0 - o.one / o.full)
    );
    let _ = writeln!(
        s,
        "G-buffer pass ms: 1 object {:.2}, 36 objects {:.2}, 400 objects {:.2}",
        o.gbuffer[0], o.gbuffer[1], o.gbuffer[2]
    );
}
