//! Where the viewer look's frame goes: a glTF file's default frame (the room environment,
//! 4× MSAA, the blurred map behind the model) timed as it is and with one setting changed at
//! a time — no multisampling, the flat ambient colour behind the model, no environment at
//! all — through one renderer, each frame rendered and read back to 8 bits. Prints the wall
//! clock and the process's CPU time (every llvmpipe thread counted, steadier on a busy
//! machine) a frame; the default is measured first and last (docs/performance.md, "From
//! Python").
//!
//! ```sh
//! cargo run --release --example viewer_look_split -- FILE.gltf [SIZE [FRAMES [VARIANTS [orbit]]]]
//! ```
//!
//! VARIANTS, comma-separated, picks some of `default`, `aa-none`, `ambient-behind` and
//! `no-environment` (default: all, the default first and last). With `orbit` the camera goes
//! round the model as the Python side-by-side's does (benches/python_side_by_side.py: 2.2 ×
//! the model's diameter away, a little above it, 35°), one step a frame, instead of the
//! file's own view. Under `valgrind --tool=callgrind` with `LP_NUM_THREADS=1`, one variant,
//! run twice with different FRAMES: the difference of the instruction counts over the
//! difference of the frames is one frame's work, the same from run to run.

use pbr_gl::scene::environment::EnvBackground;
use pbr_gl::scene::Antialiasing;
use pbr_gl::{Camera, DeviceChoice, HeadlessRenderer, Scene, View};
use std::time::Instant;

const ALL: &str = "default,aa-none,ambient-behind,no-environment,default";

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(
        !args.is_empty(),
        "usage: viewer_look_split FILE.gltf [SIZE [FRAMES [VARIANTS [orbit]]]]"
    );
    let size: u32 = args.get(1).map_or(Ok(256), |s| s.parse())?;
    let frames: usize = args.get(2).map_or(Ok(60), |s| s.parse())?;
    let variants = args.get(3).map_or(ALL, String::as_str);
    let orbit = match args.get(4).map(String::as_str) {
        None => false,
        Some("orbit") => true,
        Some(other) => anyhow::bail!("{other}: the fifth argument is `orbit` or nothing"),
    };
    anyhow::ensure!(frames > 0, "FRAMES must be at least 1");
    let mut hr = HeadlessRenderer::new(DeviceChoice::Software)?;
    let base = Scene::from_gltf(&args[0], None)?;
    anyhow::ensure!(
        base.environment.is_some(),
        "{}: not in the viewer look",
        args[0]
    );
    println!("{size}², {frames} frames each, ms a frame:");
    for variant in variants.split(',') {
        let mut scene = base.clone();
        scene.render.width = size;
        scene.render.height = size;
        match variant {
            "default" => {}
            "aa-none" => scene.render.aa = Antialiasing::None,
            "ambient-behind" => {
                if let Some(env) = scene.environment.as_mut() {
                    env.background = EnvBackground::Ambient;
                }
            }
            "no-environment" => scene.environment = None,
            other => anyhow::bail!("{other}: not one of {ALL}"),
        }
        let gpu = hr.renderer().upload(&scene)?;
        let view = |i: usize| match orbit {
            true => orbit_view(&scene, i, frames),
            false => View::of(&scene, 0.0),
        };
        hr.renderer().render_image(&gpu, &view(0))?; // compiles its programs
        let (wall, cpu) = (Instant::now(), pbr_gl::bench::cpu_seconds());
        for i in 0..frames {
            hr.renderer().render_image(&gpu, &view(i))?;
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

/// Step `i` of `n` round the model, as benches/python_side_by_side.py's camera path.
fn orbit_view(scene: &Scene, i: usize, n: usize) -> View {
    let (lo, hi) = scene.bounds();
    let (center, radius) = ((lo + hi) / 2.0, (hi - lo).length() / 2.0);
    let a = std::f32::consts::TAU * i as f32 / n as f32;
    let d = 2.2 * 2.0 * radius;
    let mut view = View::of(scene, 0.0);
    view.camera = Camera {
        target: center,
        up: Some(glam::Vec3::Y),
        fov_y_deg: 35.0,
        near: radius * 0.05,
        far: radius * 50.0,
        ..Camera::default()
    };
    view.camera
        .set_eye(center + glam::Vec3::new(d * a.sin(), 0.3 * d, d * a.cos()));
    view
}
