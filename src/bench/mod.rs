//! Benchmarks: frame and per-pass times, measured with `glFinish` and wall clock (timer queries
//! are wrong on llvmpipe). Figures are medians of repeated frames; compare within one run.

mod plot;
mod report;

pub use plot::svg_plot;
pub use report::{run, run_with_bar, BenchOptions, Comparison, ObjectsReport, Report};

use crate::error::Result;
use crate::render::{PassTimes, Renderer, View};
use crate::scene::{
    ColorMap, LightKind, Material, MeshData, Object, OrbitRig, ScalarMap, Scene, Transform,
};
use glam::Vec3;
use std::sync::Arc;

/// Median, minimum and maximum of a set of samples, in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stat {
    /// Median.
    pub median: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

impl Stat {
    fn of(samples: &mut [f64]) -> Stat {
        samples.sort_by(|a, b| a.total_cmp(b));
        let n = samples.len();
        let median = if n % 2 == 1 {
            samples[n / 2]
        } else {
            (samples[n / 2 - 1] + samples[n / 2]) / 2.0
        };
        Stat {
            median: median * 1e3,
            min: samples[0] * 1e3,
            max: samples[n - 1] * 1e3,
        }
    }
}

/// One configuration's figures: the frame, and each timed pass by name (the slots of
/// [`PassTimes`], in frame order).
#[derive(Clone, Debug)]
pub struct Row {
    /// Image side.
    pub size: u32,
    /// Number of lights.
    pub lights: usize,
    /// Whole frame, from frames of their own waited for once at their end (three-d's peer
    /// times its frames so): less than the sum of the passes, each waited for.
    pub frame: Stat,
    /// Each pass.
    pub passes: Vec<(&'static str, Stat)>,
}

impl Row {
    /// The pass called `name` (a zero [`Stat`] if there is none).
    pub fn pass(&self, name: &str) -> Stat {
        self.passes
            .iter()
            .find(|(n, _)| *n == name)
            .map_or(Stat::default(), |(_, s)| *s)
    }
}

/// The process's CPU time (user + system) in seconds, every thread counted (llvmpipe's too):
/// steadier than the wall clock on a busy machine. From /proc (in its 1/100 s ticks); 0 where
/// there is none.
pub fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command's closing parenthesis; utime and stime are the 12th and 13th.
    let fields: Vec<&str> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (ticks(11) + ticks(12)) / 100.0
}

/// Renders `view` `frames` times (after one warm-up frame), waiting at each pass, then
/// `frames` times more waiting once a frame, and returns the pass and frame statistics.
pub fn measure(
    renderer: &mut Renderer,
    scene: &crate::GpuScene,
    view: &View,
    frames: u32,
) -> Result<Row> {
    measure_frames(renderer, scene, view, frames, false)
}

/// As [`measure`], each frame drawn for its 8-bit image alone (fused where it can be).
pub fn measure_for_image(
    renderer: &mut Renderer,
    scene: &crate::GpuScene,
    view: &View,
    frames: u32,
) -> Result<Row> {
    measure_frames(renderer, scene, view, frames, true)
}

fn measure_frames(
    renderer: &mut Renderer,
    scene: &crate::GpuScene,
    view: &View,
    frames: u32,
    for_image: bool,
) -> Result<Row> {
    let draw = |renderer: &mut Renderer, t: Option<&mut PassTimes>| match for_image {
        true => renderer.draw_for_image(scene, view, t),
        false => renderer.draw_timed(scene, view, t),
    };
    let mut all: Vec<PassTimes> = Vec::new();
    for i in 0..=frames {
        let mut t = PassTimes::default();
        draw(renderer, Some(&mut t))?;
        let start = std::time::Instant::now();
        renderer.tonemap(&view.settings)?;
        crate::gl::finish(renderer.gl());
        t.add("tonemap", start.elapsed().as_secs_f64());
        if i > 0 {
            all.push(t);
        }
    }
    // The frame itself from frames of their own, waited for once at their end: the waits at
    // each pass above keep llvmpipe from binning a pass while its threads rasterize the last
    // one, so their sum is more than the frame a user gets (and than three-d's, timed so).
    let mut whole: Vec<f64> = Vec::with_capacity(frames as usize);
    for _ in 0..frames {
        let start = std::time::Instant::now();
        draw(renderer, None)?;
        renderer.tonemap(&view.settings)?;
        crate::gl::finish(renderer.gl());
        whole.push(start.elapsed().as_secs_f64());
    }
    let stat = |f: &dyn Fn(&PassTimes) -> f64| Stat::of(&mut all.iter().map(f).collect::<Vec<_>>());
    Ok(Row {
        size: view.settings.width,
        lights: view.lights.len(),
        frame: Stat::of(&mut whole),
        passes: PassTimes::names()
            .into_iter()
            .filter(|n| *n != "setup")
            .map(|n| (n, stat(&|t| t.get(n))))
            .collect(),
    })
}

/// The view of `scene` at `size`² with `lights` lights of the original's rig (the scene's own
/// rig if it has one, re-counted): point lights, or with `spots` each a spot light at the same
/// place aimed at the scene's centre, its cone just wide enough for the scene's bounding
/// sphere — the lights the three-d peer (benches/peer-threed) draws. (A point light outside
/// the scene, as the rig's are, has a 2D map too: the frames cost the same.)
pub fn view_with(scene: &Scene, size: u32, lights: u32, spots: bool) -> View {
    let mut settings = scene.render.clone();
    settings.width = size;
    settings.height = size;
    let rig = OrbitRig {
        count: lights,
        ..scene.orbit.unwrap_or_default()
    };
    let mut lights = rig.lights(0.0);
    if spots {
        let (lo, hi) = scene.bounds();
        let (center, radius) = ((lo + hi) / 2.0, (hi - lo).length() / 2.0);
        for l in &mut lights {
            let to_center = center - l.position;
            let outer_deg = (radius / to_center.length()).min(0.99).asin().to_degrees();
            l.kind = LightKind::Spot {
                direction: to_center.normalize(),
                // A degree of smooth edge (three-d's cone is hard): at the bounding sphere's
                // rim, outside what the camera sees of the scene.
                inner_deg: (outer_deg - 1.0).max(0.0),
                outer_deg,
            };
        }
    }
    View {
        camera: scene.camera,
        settings,
        lights,
    }
}

/// A floor of `n` x `n` square tiles covering `coverage` of a square view seen from straight
/// above, as one object, or as one object per tile: the same pixels either way.
pub fn tiles_scene(n: u32, coverage: f32, split: bool) -> Scene {
    let mut scene = Scene::default();
    scene.camera.theta_deg = 90.0;
    scene.camera.phi_deg = 90.0;
    scene.camera.distance = 10.0;
    // Half the view's width at the target: tan(fov/2) * distance.
    let half = (scene.camera.fov_y_deg.to_radians() / 2.0).tan() * scene.camera.distance;
    let side = 2.0 * half * coverage.sqrt();
    let tile = side / n as f32;
    let material = Material {
        albedo: ColorMap::Constant([0.6, 0.5, 0.4]),
        normal: None,
        metalness: ScalarMap::Constant(0.0),
        roughness: ScalarMap::Constant(0.5),
        ..Material::default()
    };
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    let mut objects = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let c = Vec3::new(
                -side / 2.0 + (i as f32 + 0.5) * tile,
                0.0,
                -side / 2.0 + (j as f32 + 0.5) * tile,
            );
            if split {
                objects.push(Object {
                    name: format!("tile {i},{j}"),
                    mesh: Arc::new(MeshData::plane(tile, tile, 1.0)),
                    material: material.clone(),
                    transform: Transform {
                        translate: c,
                        ..Transform::default()
                    },
                    placement: glam::Mat4::IDENTITY,
                });
            } else {
                let base = positions.len() as u32;
                for (dx, dz) in [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
                    positions.push([c.x + dx * tile / 2.0, 0.0, c.z + dz * tile / 2.0]);
                }
                indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
    }
    if !split {
        let mesh = MeshData::from_triangles("tiles", positions, None, None, indices)
            .expect("tiles are a valid mesh");
        objects.push(Object {
            name: "tiles".into(),
            mesh: Arc::new(mesh),
            material,
            transform: Transform::default(),
            placement: glam::Mat4::IDENTITY,
        });
    }
    scene.objects = objects;
    scene
}

/// The least-squares slope of `y` against `x` (ms per light).
pub fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if points.len() < 2 {
        return f64::NAN;
    }
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let cov: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let var: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    cov / var
}

/// Screenshot throughput through the library: `n` different `size`² scenes (the material sweep,
/// each with its own light colour, exposure and camera angle) rendered by one reused renderer —
/// upload, frame, 8-bit read-back — as a screenshot-test suite would. Returns the per-render
/// statistics (ms) and the mean.
pub fn screenshots(renderer: &mut Renderer, n: u32, size: u32) -> Result<(Stat, f64)> {
    if n == 0 {
        return Err(crate::Error::Invalid {
            what: "bench",
            message: "--screenshots 0: give at least one render".into(),
        });
    }
    let base = Scene::spheres();
    let mut times = Vec::with_capacity(n as usize);
    for i in 0..n {
        let mut s = base.clone();
        let t = i as f32 / n.max(1) as f32;
        s.render.width = size;
        s.render.height = size;
        s.render.exposure = 0.5 + t;
        s.camera.theta_deg = 70.0 + 40.0 * t;
        for l in &mut s.lights {
            l.color = glam::Vec3::new(1.0, 1.0 - 0.5 * t, 0.5 + 0.5 * t);
        }
        let start = std::time::Instant::now();
        let gpu = renderer.upload(&s)?;
        let view = View::of(&s, 0.0);
        let image = renderer.render_image(&gpu, &view)?;
        times.push(start.elapsed().as_secs_f64());
        debug_assert_eq!(image.width(), size);
    }
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64 * 1e3;
    Ok((Stat::of(&mut times), mean))
}

/// `bench --environment SPEC`: lights `scene` by the environment `SPEC` names (studio, sky, a
/// map file) after timing its precomputation ([`environment_ready`]); returns that line.
pub fn add_environment(renderer: &mut Renderer, scene: &mut Scene, spec: &str) -> Result<String> {
    let env = crate::scene::environment_named(spec)?;
    let line = environment_ready(renderer, &env, 5)?;
    scene.environment = Some(env);
    Ok(line)
}

/// The time from an environment to its maps ready on the GPU (the CPU's inputs, the GPU's
/// prefiltered levels and split-sum table, waited for), over `n` uploads: a line to print.
pub fn environment_ready(
    renderer: &mut Renderer,
    env: &crate::scene::environment::Environment,
    n: u32,
) -> Result<String> {
    let scene = Scene {
        environment: Some(env.clone()),
        ..Scene::default()
    };
    let mut times = Vec::with_capacity(n as usize);
    for _ in 0..n.max(1) {
        let start = std::time::Instant::now();
        let gpu = renderer.upload(&scene)?;
        crate::gl::finish(renderer.gl());
        times.push(start.elapsed().as_secs_f64());
        drop(gpu);
    }
    let s = Stat::of(&mut times);
    let img = env.source.image(1024);
    Ok(format!(
        "environment {} ({}x{}) ready on the GPU: median {:.0} ms [{:.0}-{:.0}] over {} uploads",
        img.name.display(),
        img.width,
        img.height,
        s.median,
        s.min,
        s.max,
        times.len()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_seconds_counts_this_process_working() {
        let (cpu, wall) = (cpu_seconds(), std::time::Instant::now());
        // Busy for 50 ms of CPU time (five of /proc's ticks), or 10 s of the clock at most.
        while cpu_seconds() - cpu < 0.05 && wall.elapsed().as_secs() < 10 {
            std::hint::black_box((0..1000u64).sum::<u64>());
        }
        let spent = cpu_seconds() - cpu;
        assert!(spent >= 0.05, "{cpu} s, then {spent} s more");
    }

    #[test]
    fn slope_and_stats() {
        assert!((slope(&[(1.0, 3.0), (5.0, 11.0), (10.0, 21.0)]) - 2.0).abs() < 1e-12);
        let s = Stat::of(&mut [3.0, 1.0, 2.0]);
        assert_eq!((s.median, s.min, s.max), (2000.0, 1000.0, 3000.0));
        let svg = svg_plot("t", "x", "y", &[("a".into(), vec![(1.0, 2.0), (2.0, 3.0)])]);
        assert!(
            svg.starts_with("<svg")
                && svg.contains("polyline")
                && svg.trim_end().ends_with("</svg>")
        );
    }
}
