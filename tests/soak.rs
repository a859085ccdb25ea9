//! Long runs in one process: many renders of varied small scenes through one reused
//! `HeadlessRenderer`, every frame finite, resident memory flat after warm-up. The suite runs a
//! short version; `PBR_GL_SOAK_RENDERS=10000 cargo test --release --test soak` the long one
//! (docs/reliability.md records it).

mod common;

use glam::Vec3;
use pbr_gl::render::ssao::SsaoSettings;
use pbr_gl::scene::{MeshData, Transform};
use pbr_gl::{Light, Scene};

fn rss_kib() -> u64 {
    pbr_gl::gl::resident_kib()
}

/// Scene number `i`: a few objects, lights of every kind, sizes, modes and SSAO varied.
fn scene(i: usize) -> Scene {
    let size = [32, 48, 64][i % 3];
    let mut s = common::empty_scene(size);
    s.render.ambient = Vec3::splat(0.2);
    s.render.pass_mut::<SsaoSettings>().enabled = i % 4 == 1;
    s.render.lighting = if i % 2 == 0 {
        pbr_gl::scene::LightingMode::PerLight
    } else {
        pbr_gl::scene::LightingMode::SinglePass
    };
    s.render.shadow.map_size = [64, 128][i % 2];
    s.objects.push(common::constant_object(
        "floor",
        MeshData::plane(4.0, 4.0, 1.0),
        [0.6, 0.5, 0.4],
        0.0,
        0.6,
        Transform::default(),
    ));
    for k in 0..(1 + i % 3) {
        s.objects.push(common::constant_object(
            "ball",
            MeshData::uv_sphere(0.3, 12, 6),
            [0.9, 0.6, 0.5],
            (k % 2) as f32,
            0.2 + 0.3 * k as f32,
            Transform {
                translate: Vec3::new(k as f32 - 1.0, 0.3, (i % 5) as f32 * 0.2 - 0.4),
                ..Transform::default()
            },
        ));
    }
    let t = i as f32 * 0.37;
    s.lights = vec![
        Light::point(
            Vec3::new(t.cos() * 3.0, 2.5, t.sin() * 3.0),
            Vec3::ONE,
            30.0,
        ),
        Light::spot(
            Vec3::new(0.0, 3.0, 0.0),
            Vec3::NEG_Y,
            20.0,
            30.0,
            Vec3::ONE,
            20.0,
        ),
        Light::directional(Vec3::new(-1.0, -2.0, -0.5), Vec3::ONE, 1.0),
    ];
    if i % 3 == 0 {
        // A point light inside the scene: the cube map.
        s.lights
            .push(Light::point(Vec3::new(0.0, 0.5, 0.8), Vec3::ONE, 5.0));
    }
    s.camera.distance = 6.0;
    s
}

/// The tests here measure the process's resident memory: they run one at a time, so that one
/// test's allocations (a shader reload compiles every program) are not counted in another's.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn renders_in_one_process_stay_finite_and_memory_stays_flat() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let n: usize = std::env::var("PBR_GL_SOAK_RENDERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(240);
    let mut r = common::renderer();
    let warm_up = (n / 4).max(24);
    let mut after_warm_up = 0;
    let start = std::time::Instant::now();
    for i in 0..n {
        let s = scene(i);
        let frame = r.render(&s, 0.0).unwrap();
        common::assert_finite(&format!("render {i}"), &frame.luminance);
        if i + 1 == warm_up {
            after_warm_up = rss_kib();
        }
    }
    let end = rss_kib();
    let growth = end as f64 / after_warm_up.max(1) as f64 - 1.0;
    println!(
        "{n} renders in {:.1} s; resident memory after {warm_up}: {} MiB, at the end: {} MiB ({:+.1}%)",
        start.elapsed().as_secs_f64(),
        after_warm_up / 1024,
        end / 1024,
        growth * 100.0
    );
    if after_warm_up > 0 {
        assert!(
            growth <= 0.05,
            "resident memory grew by {:.1}%",
            growth * 100.0
        );
    }
}

#[test]
fn shader_reloads_keep_the_number_of_gl_objects() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut r = common::renderer();
    let s = scene(1);
    r.render(&s, 0.0).unwrap();
    let shaders = pbr_gl::render::Shaders::builtin();
    r.renderer().reload_shaders(&shaders).unwrap();
    r.render(&s, 0.0).unwrap();
    let live = pbr_gl::gl::live_objects(r.renderer().gl());
    let rss0 = rss_kib();
    let n: usize = std::env::var("PBR_GL_SOAK_RELOADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    for _ in 0..n {
        r.renderer().reload_shaders(&shaders).unwrap();
        r.render(&s, 0.0).unwrap();
    }
    let rss = rss_kib();
    println!(
        "{n} shader reloads: live GL objects {live} -> {}; resident memory {} -> {} KiB ({:.0} KiB a reload)",
        pbr_gl::gl::live_objects(r.renderer().gl()),
        rss0,
        rss,
        (rss as f64 - rss0 as f64) / n as f64
    );
    assert_eq!(pbr_gl::gl::live_objects(r.renderer().gl()), live);
}
