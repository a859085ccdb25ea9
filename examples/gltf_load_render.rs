//! Per-scene load + render of glTF files in the library, as a dataset script does it: one
//! renderer, then for each file `Scene::from_gltf` (the viewer look), `upload`, one 256²
//! frame read back to 8 bits. Prints each file's median over `REPEATS` runs (the first run of
//! the first file also precomputes the viewer look's room environment, which later uploads
//! share) — the pbr-gl half of `benches/gltf-side-by-side.sh`.
//!
//! ```sh
//! cargo run --release --example gltf_load_render -- FILE.gltf...
//! ```

use pbr_gl::{DeviceChoice, HeadlessRenderer, Scene, View};
use std::time::Instant;

const REPEATS: usize = 5;

fn main() -> anyhow::Result<()> {
    let files: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(!files.is_empty(), "usage: gltf_load_render FILE.gltf...");
    let start = Instant::now();
    let mut hr = HeadlessRenderer::new(DeviceChoice::Software)?;
    println!(
        "pbr-gl: renderer made in {:.0} ms",
        start.elapsed().as_secs_f64() * 1e3
    );
    let mut total = 0.0;
    for file in &files {
        let mut ms = Vec::new();
        for _ in 0..REPEATS {
            let t = Instant::now();
            let mut scene = Scene::from_gltf(file, None)?;
            scene.render.width = 256;
            scene.render.height = 256;
            let gpu = hr.renderer().upload(&scene)?;
            let image = hr.renderer().render_image(&gpu, &View::of(&scene, 0.0))?;
            anyhow::ensure!(image.width() == 256, "rendered");
            ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let first = ms[0];
        ms.sort_by(f64::total_cmp);
        total += ms[REPEATS / 2];
        let name = std::path::Path::new(file)
            .file_stem()
            .unwrap()
            .to_string_lossy();
        println!(
            "pbr-gl: {name}: load + render median {:.0} ms (first {first:.0})",
            ms[REPEATS / 2]
        );
    }
    println!("pbr-gl: sum of the medians {total:.0} ms");
    Ok(())
}
