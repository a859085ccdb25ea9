//! The default frame of a scene lit by N of the rig's lights as spot lights aimed at its
//! centre (the lights `pbr-gl bench --spots` and the three-d peer draw), through one renderer,
//! each frame rendered and read back to 8 bits: the median and fastest wall-clock time and the
//! process's CPU time a frame, for each N (docs/performance.md, "The G-buffer's groups, front
//! to back").
//!
//! ```sh
//! cargo run --release --example rig_frames -- SCENE.toml [LIGHTS [FRAMES [SIZE]]]
//! ```
//!
//! LIGHTS is a comma-separated list (default 1,10), FRAMES the frames timed for each after one
//! that compiles the programs (default 9), SIZE the square image's side (default 1024). On a
//! machine too busy for clocks to mean much, run it under `valgrind --tool=callgrind` with
//! `LP_NUM_THREADS=1`, twice with different FRAMES: the difference of the instruction counts
//! over the difference of the frames is one frame's work, the same from run to run.

use pbr_gl::{DeviceChoice, HeadlessRenderer, Scene};
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(
        !args.is_empty(),
        "usage: rig_frames SCENE.toml [LIGHTS [FRAMES [SIZE]]]"
    );
    let lights = args.get(1).map_or("1,10", String::as_str);
    let frames: usize = args.get(2).map_or(Ok(9), |s| s.parse())?;
    let size: u32 = args.get(3).map_or(Ok(1024), |s| s.parse())?;
    anyhow::ensure!(frames > 0, "FRAMES must be at least 1");
    let mut hr = HeadlessRenderer::new(DeviceChoice::Software)?;
    let scene = Scene::load(&args[0])?;
    println!("{size}², {frames} frames each, ms a frame:");
    for n in lights.split(',') {
        let view = pbr_gl::bench::view_with(&scene, size, n.trim().parse()?, true);
        let mut sized = scene.clone();
        sized.render = view.settings.clone();
        let gpu = hr.renderer().upload(&sized)?;
        hr.renderer().render_image(&gpu, &view)?; // compiles its programs
        let cpu = pbr_gl::bench::cpu_seconds();
        let mut wall: Vec<f64> = (0..frames)
            .map(|_| {
                let start = Instant::now();
                hr.renderer().render_image(&gpu, &view)?;
                Ok(start.elapsed().as_secs_f64() * 1e3)
            })
            .collect::<anyhow::Result<_>>()?;
        let cpu = (pbr_gl::bench::cpu_seconds() - cpu) * 1e3 / frames as f64;
        wall.sort_by(f64::total_cmp);
        println!(
            "{n:>3} lights: wall median {:8.2}, fastest {:8.2}; cpu {:8.2}",
            wall[frames / 2],
            wall[0],
            cpu
        );
    }
    Ok(())
}
