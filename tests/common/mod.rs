//! Helpers shared by the integration tests: scenes built in code, a CPU ray caster that is
//! independent of the GPU's rasterization, and the location of the shared third-party assets.
#![allow(dead_code)]

use glam::{DMat4, DVec3, DVec4, Vec3};
use pbr_gl::scene::{ColorMap, Material, MeshData, Object, ScalarMap, Transform};
use pbr_gl::{Camera, HeadlessRenderer, RenderSettings, Scene};
use std::path::PathBuf;
use std::sync::Arc;

/// A renderer on Mesa's software device (each test makes its own: contexts are per thread).
pub fn renderer() -> HeadlessRenderer {
    HeadlessRenderer::new(pbr_gl::DeviceChoice::Software).expect("a headless EGL context on Mesa")
}

/// The maps of the objects `pick` picks (by index) made constants, no normal map (their mean
/// look does not matter): drawn without sampling (`MATERIAL 0`, gbuffer.glsl) where they may be.
pub fn constant_maps(s: &mut Scene, pick: fn(usize) -> bool) {
    use pbr_gl::scene::{ColorMap, ScalarMap};
    for (i, o) in s.objects.iter_mut().enumerate().filter(|(i, _)| pick(*i)) {
        let m = &mut o.material;
        m.albedo = ColorMap::Constant([0.2 + 0.1 * i as f32, 0.5, 0.3]);
        m.normal = None;
        m.metalness = ScalarMap::Constant(if i % 2 == 0 { 0.0 } else { 1.0 });
        m.roughness = ScalarMap::Constant(0.3 + 0.1 * i as f32);
        m.occlusion = ScalarMap::Constant(1.0);
        assert!(!m.samples_maps());
    }
}

/// The built-in default scene at 96 x 72 with `lights` lights in its orbiting rig.
pub fn small_default_scene(lights: u32) -> Scene {
    let mut s = Scene::default_scene().unwrap();
    s.render.width = 96;
    s.render.height = 72;
    if let Some(rig) = s.orbit.as_mut() {
        rig.count = lights;
    }
    s
}

/// The data outputs (depth, normals, ids) of `scene` from its own camera, on a renderer of
/// its own.
pub fn data_of(scene: &Scene) -> pbr_gl::render::data::Data {
    let mut r = renderer();
    let gpu = r.renderer().upload(scene).unwrap();
    r.renderer()
        .render_data(&gpu, &pbr_gl::render::View::of(scene, 0.0))
        .unwrap()
}

/// An object with constant maps.
pub fn constant_object(
    name: &str,
    mesh: MeshData,
    albedo: [f32; 3],
    metalness: f32,
    roughness: f32,
    transform: Transform,
) -> Object {
    Object {
        name: name.into(),
        mesh: Arc::new(mesh),
        material: Material {
            albedo: ColorMap::Constant(albedo),
            normal: None,
            metalness: ScalarMap::Constant(metalness),
            roughness: ScalarMap::Constant(roughness),
            ..Material::default()
        },
        transform,
        placement: glam::Mat4::IDENTITY,
    }
}

/// A scene with no objects and no lights, black ambient, at `size`².
pub fn empty_scene(size: u32) -> Scene {
    Scene {
        render: RenderSettings {
            width: size,
            height: size,
            ambient: Vec3::ZERO,
            shadow: pbr_gl::scene::ShadowSettings {
                map_size: 1024,
                ..Default::default()
            },
            ..Default::default()
        },
        camera: Camera::default(),
        ..Default::default()
    }
}

/// A ray through the centre of pixel (x, y) (x right, y down, as in the read-back image).
pub fn pixel_ray(scene: &Scene, x: u32, y: u32) -> (DVec3, DVec3) {
    subpixel_ray(scene, x as f64 + 0.5, y as f64 + 0.5)
}

/// A ray through the point (x, y) of the image, in pixels from its top-left corner.
pub fn subpixel_ray(scene: &Scene, x: f64, y: f64) -> (DVec3, DVec3) {
    let (w, h) = (scene.render.width as f64, scene.render.height as f64);
    let c = &scene.camera;
    let vp = (c.projection((w / h) as f32) * c.view()).as_dmat4();
    let inv = vp.inverse();
    let ndc_x = x / w * 2.0 - 1.0;
    let ndc_y = 1.0 - y / h * 2.0;
    let unproject = |z: f64| {
        let p = inv * DVec4::new(ndc_x, ndc_y, z, 1.0);
        p.truncate() / p.w
    };
    let origin = c.eye().as_dvec3();
    let dir = (unproject(1.0) - unproject(-1.0)).normalize();
    (origin, dir)
}

/// A hit: distance along the ray, point, geometric unit normal (facing the ray), object index.
pub struct Hit {
    pub t: f64,
    pub p: DVec3,
    pub n: DVec3,
    pub object: usize,
}

/// Möller–Trumbore against every triangle of every object, in f64.
pub fn raycast(scene: &Scene, origin: DVec3, dir: DVec3, t_max: f64) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (oi, o) in scene.objects.iter().enumerate() {
        let m: DMat4 = o.model_matrix().as_dmat4();
        let world: Vec<DVec3> = o
            .mesh
            .positions
            .iter()
            .map(|p| m.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)))
            .collect();
        for f in o.mesh.indices.chunks_exact(3) {
            let (a, b, c) = (
                world[f[0] as usize],
                world[f[1] as usize],
                world[f[2] as usize],
            );
            let (e1, e2) = (b - a, c - a);
            let pv = dir.cross(e2);
            let det = e1.dot(pv);
            if det.abs() < 1e-14 {
                continue;
            }
            let tv = origin - a;
            let u = tv.dot(pv) / det;
            if !(0.0..=1.0).contains(&u) {
                continue;
            }
            let qv = tv.cross(e1);
            let v = dir.dot(qv) / det;
            if v < 0.0 || u + v > 1.0 {
                continue;
            }
            let t = e2.dot(qv) / det;
            if t <= 1e-9 || t >= t_max || best.as_ref().is_some_and(|h| h.t <= t) {
                continue;
            }
            let mut n = e1.cross(e2).normalize();
            if n.dot(dir) > 0.0 {
                n = -n;
            }
            best = Some(Hit {
                t,
                p: origin + dir * t,
                n,
                object: oi,
            });
        }
    }
    best
}

/// The folder of the shared third-party assets, if present. Absent (a user's clone): `None`,
/// after saying so; but when `PBR_GL_REQUIRE_SHARED_ASSETS=1` (set by `.ci/run`) absence fails.
pub fn shared_assets(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("PBR_GL_SHARED_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/assets"));
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("PBR_GL_REQUIRE_SHARED_ASSETS").as_deref() == Ok("1") {
        panic!(
            "{test}: the shared assets are required (PBR_GL_REQUIRE_SHARED_ASSETS=1) but {} does not exist",
            dir.display()
        );
    }
    eprintln!(
        "{test}: SKIPPED — the third-party test assets are not at {} (set PBR_GL_SHARED_ASSETS to their folder)",
        dir.display()
    );
    None
}

/// Asserts a luminance buffer holds only finite, non-negative values.
pub fn assert_finite(name: &str, lum: &image::Rgba32FImage) {
    let bad = lum
        .pixels()
        .filter(|p| p.0.iter().any(|c| !c.is_finite() || *c < 0.0))
        .count();
    assert_eq!(
        bad, 0,
        "{name}: {bad} pixels hold NaN, Inf or negative luminance"
    );
}

/// Whether the segment a → b passes through the axis-aligned box (lo, hi) grown by `grow`
/// (shrunk when negative).
pub fn segment_hits_box(a: DVec3, b: DVec3, lo: DVec3, hi: DVec3, grow: f64) -> bool {
    let (lo, hi) = (lo - DVec3::splat(grow), hi + DVec3::splat(grow));
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for i in 0..3 {
        if d[i].abs() < 1e-12 {
            if a[i] < lo[i] || a[i] > hi[i] {
                return false;
            }
            continue;
        }
        let (u, v) = ((lo[i] - a[i]) / d[i], (hi[i] - a[i]) / d[i]);
        t0 = t0.max(u.min(v));
        t1 = t1.min(u.max(v));
    }
    t0 <= t1
}

/// Every covered pixel of the frame of `s` with n·v ≥ `min_nov` (−1: all): (normal, unit
/// vector to the eye, luminance), the geometry from the G-buffer read back; every pixel of the
/// frame checked finite and non-negative.
pub fn sphere_pixels(s: &pbr_gl::Scene, min_nov: f64) -> Vec<(DVec3, DVec3, DVec3)> {
    let mut r = renderer();
    let frame = r.render(s, 0.0).unwrap();
    assert_finite("sphere", &frame.luminance);
    let (a, b) = r.renderer().read_gbuffer();
    let eye = s.camera.eye().as_dvec3();
    let mut out = Vec::new();
    for (x, y, pa) in a.enumerate_pixels() {
        let pb = b.get_pixel(x, y);
        let normal = DVec3::new(pa[3] as f64, pb[0] as f64, pb[1] as f64);
        if normal.length() < 0.5 {
            continue;
        }
        let p = DVec3::new(pa[0] as f64, pa[1] as f64, pa[2] as f64);
        let n = normal.normalize();
        let v = (eye - p).normalize();
        if n.dot(v) < min_nov {
            continue;
        }
        let l = frame.luminance.get_pixel(x, y);
        out.push((n, v, DVec3::new(l[0] as f64, l[1] as f64, l[2] as f64)));
    }
    out
}

/// The Khronos sample models of the shared assets, under `khronos-gltf/`.
pub const KHRONOS_MODELS: [&str; 7] = [
    "Avocado/Avocado.gltf",
    "BoomBoxWithAxes/BoomBoxWithAxes.gltf",
    "Cameras/Cameras.gltf",
    "NormalTangentTest/NormalTangentTest.gltf",
    "Suzanne/Suzanne.gltf",
    "TextureCoordinateTest/TextureCoordinateTest.gltf",
    "TextureSettingsTest/TextureSettingsTest.glb",
];

/// The largest difference in steps, and the share of channels that differ by more than one.
pub fn compare(a: &image::RgbaImage, b: &image::RgbaImage) -> (u8, f64) {
    let d: Vec<u8> = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .collect();
    let differ = d.iter().filter(|&&x| x > 1).count();
    (*d.iter().max().unwrap(), differ as f64 / d.len() as f64)
}
