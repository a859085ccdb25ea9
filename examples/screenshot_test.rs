//! A screenshot test as another project would write one: a scene built in code, rendered
//! headless, compared with a golden image by the same FLIP check pbr-gl's own tests use.
//!
//! ```sh
//! PBR_GL_BLESS=1 cargo run --example screenshot_test   # write the golden (once, then commit it)
//! cargo run --example screenshot_test                  # compare; writes -diff.png on failure
//! ```

use glam::Vec3;
use pbr_gl::scene::{ColorMap, Material, MeshData, Object, ScalarMap, Transform};
use pbr_gl::{compare, DeviceChoice, HeadlessRenderer, Light, Scene};
use std::sync::Arc;

fn main() -> anyhow::Result<()> {
    // A copper sphere on a grey floor, one warm light: every field said where it is used.
    let mut scene = Scene::default();
    scene.render.width = 256;
    scene.render.height = 256;
    scene.camera.target = Vec3::new(0.0, 0.5, 0.0);
    scene.camera.distance = 5.0;
    scene.objects = vec![
        Object::new(
            "floor",
            Arc::new(MeshData::plane(4.0, 4.0, 1.0)),
            Material {
                albedo: ColorMap::Constant([0.5, 0.5, 0.5]),
                roughness: ScalarMap::Constant(0.8),
                ..Material::default()
            },
            Transform::default(),
        ),
        Object::new(
            "copper",
            Arc::new(MeshData::uv_sphere(0.5, 48, 24)),
            Material {
                albedo: ColorMap::Constant([0.955, 0.638, 0.538]),
                normal: None,
                metalness: ScalarMap::Constant(1.0),
                roughness: ScalarMap::Constant(0.3),
                ..Material::default()
            },
            Transform {
                translate: Vec3::new(0.0, 0.5, 0.0),
                ..Transform::default()
            },
        ),
    ];
    scene.lights.push(Light::point(
        Vec3::new(3.0, 4.0, 2.0),
        Vec3::new(1.0, 0.9, 0.8),
        120.0,
    ));

    let mut renderer = HeadlessRenderer::new(DeviceChoice::Software)?;
    let frame = renderer.render(&scene, 0.0)?;

    let golden = std::path::Path::new("target/screenshot_test-golden.png");
    let stats = compare::compare_with_golden(&frame.image, golden, compare::DEFAULT_THRESHOLDS)?;
    println!("{}: {stats}", golden.display());
    Ok(())
}
