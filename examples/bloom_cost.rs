//! What bloom costs: the default scene's frame (draw, post chain, 8-bit read-back) with bloom
//! off and on, alternating in one run, at 512² and 1024². Prints each median over `RUNS`
//! frames and the ratio (docs/performance.md; the machines are shared: compare ratios).
//!
//! ```sh
//! cargo run --release --example bloom_cost
//! ```

use pbr_gl::render::bloom::BloomSettings;
use pbr_gl::{DeviceChoice, HeadlessRenderer, Scene, View};
use std::time::Instant;

const RUNS: usize = 9;

fn main() -> anyhow::Result<()> {
    let mut hr = HeadlessRenderer::new(DeviceChoice::Software)?;
    for size in [512, 1024] {
        let mut scene = Scene::default_scene()?;
        scene.render.width = size;
        scene.render.height = size;
        let gpu = hr.renderer().upload(&scene)?;
        let mut times = [Vec::new(), Vec::new()];
        for run in 0..=RUNS {
            for (on, t) in times.iter_mut().enumerate() {
                scene.render.pass_mut::<BloomSettings>().enabled = on == 1;
                let start = Instant::now();
                let image = hr.renderer().render_image(&gpu, &View::of(&scene, 0.0))?;
                anyhow::ensure!(image.width() == size, "rendered");
                if run > 0 {
                    t.push(start.elapsed().as_secs_f64() * 1e3); // the first run warms up
                }
            }
        }
        let median = |t: &mut Vec<f64>| {
            t.sort_by(f64::total_cmp);
            t[t.len() / 2]
        };
        let (off, on) = (median(&mut times[0]), median(&mut times[1]));
        println!(
            "{size}²: bloom off {off:.1} ms, on {on:.1} ms: +{:.1} ms, {:.2}x the frame",
            on - off,
            on / off
        );
    }
    Ok(())
}
