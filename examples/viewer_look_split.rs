//! Where the viewer look's frame goes: a glTF file's default frame (the room environment,
//! 4× MSAA, the blurred map behind the model) timed as it is and with one setting changed at
//! a time — no multisampling, the flat ambient colour behind the model, no environment at
//! all — through one renderer, each frame rendered and read back to 8 bits. Prints the wall
//! clock and the process's CPU time (every llvmpipe thread counted, steadier on a busy
//! machine) a frame; the default is measured first and last (docs/performance.md, "From
//! Python").
//!
//! ```sh
//! cargo run --release --example viewer_look_split -- FILE.gltf [SIZE [FRAMES]]
//! ```

use pbr_gl::scene::environment::EnvBackground;
use pbr_gl::scene::Antialiasing;
use pbr_gl::{DeviceChoice, HeadlessRenderer, Scene, View};
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(
        !args.is_empty(),
        "usage: viewer_look_split FILE.gltf [SIZE [FRAMES]]"
    );
    let size: u32 = args.get(1).map_or(Ok(256), |s| s.parse())?;
    let frames: usize = args.get(2).map_or(Ok(60), |s| s.parse())?;
    let mut hr = HeadlessRenderer::new(DeviceChoice::Software)?;
    let base = Scene::from_gltf(&args[0], None)?;
    anyhow::ensure!(
        base.environment.is_some(),
        "{}: not in the viewer look",
        args[0]
    );
    println!("{size}², {frames} frames each, ms a frame:");
    for variant in [
        "as it is",
        "aa none",
        "ambient behind",
        "no environment",
        "as it is",
    ] {
        let mut scene = base.clone();
        scene.render.width = size;
        scene.render.height = size;
        match variant {
            "aa none" => scene.render.aa = Antialiasing::None,
            "ambient behind" => {
                if let Some(env) = scene.environment.as_mut() {
                    env.background = EnvBackground::Ambient;
                }
            }
            "no environment" => scene.environment = None,
            _ => {}
        }
        let gpu = hr.renderer().upload(&scene)?;
        hr.renderer().render_image(&gpu, &View::of(&scene, 0.0))?; // compiles its programs
        let (wall, cpu) = (Instant::now(), pbr_gl::bench::cpu_seconds());
        for _ in 0..frames {
            hr.renderer().render_image(&gpu, &View::of(&scene, 0.0))?;
        }
        let per = |s: f64| s * 1e3 / frames as f64;
        println!(
            "{variant:16} wall {:7.2}  cpu {:7.2}",
            per(wall.elapsed().as_secs_f64()),
            per(pbr_gl::bench::cpu_seconds() - cpu)
        );
    }
    Ok(())
}
