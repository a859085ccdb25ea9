//! The default scene's own assets, generated here, reproducibly: the same bytes on every run
//! (`pbr-gl generate-assets` rewrites `assets/default/`; a test checks the committed files and
//! the ones compiled into the binary still match).
//!
//! Everything is procedural: a hashed lattice noise (no random state), Worley cells for the
//! hammer marks, ring patterns for wood. Height fields become tangent-space normal maps in the
//! OpenGL convention (+Y = towards growing v = up in the image).

use crate::error::Result;
use crate::scene::MeshData;
use glam::{Vec2, Vec3};
use std::path::Path;

/// Side of the large maps; the scene folder stays under 5 MiB.
const BIG: u32 = 512;
/// Side of the maps whose detail is low.
const SMALL: u32 = 256;

// ---------------------------------------------------------------------------------------------
// Noise

/// A 32-bit integer hash (a variant of the "lowbias32" finaliser) → [0, 1).
fn hash(x: i32, y: i32, seed: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

fn smooth(t: f32) -> f32 {
    t * t * (3.0 - 2.0 * t)
}

/// Value noise with lattice period `period` (so the texture tiles), in [0, 1).
fn value_noise(p: Vec2, period: i32, seed: u32) -> f32 {
    let i = p.floor();
    let f = p - i;
    let (ix, iy) = (i.x as i32, i.y as i32);
    let w = |x: i32, y: i32| hash(x.rem_euclid(period), y.rem_euclid(period), seed);
    let (u, v) = (smooth(f.x), smooth(f.y));
    let a = w(ix, iy) + (w(ix + 1, iy) - w(ix, iy)) * u;
    let b = w(ix, iy + 1) + (w(ix + 1, iy + 1) - w(ix, iy + 1)) * u;
    a + (b - a) * v
}

/// Fractal sum of `octaves` value noises, starting at `period` lattice cells per tile; [0, 1).
fn fbm(uv: Vec2, period: i32, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut amp, mut norm) = (0.0, 1.0, 0.0);
    let mut p = period;
    for o in 0..octaves {
        sum += amp * value_noise(uv * p as f32, p, seed + o * 101);
        norm += amp;
        amp *= 0.5;
        p *= 2;
    }
    sum / norm
}

/// Distance from `uv` (in cell units) to the nearest of one jittered point per cell, tiling
/// with `period` cells; also that point's hash.
fn worley(p: Vec2, period: i32, seed: u32) -> (f32, f32) {
    let i = p.floor();
    let mut best = (f32::MAX, 0.0);
    for dy in -1..=1 {
        for dx in -1..=1 {
            let (cx, cy) = (i.x as i32 + dx, i.y as i32 + dy);
            let (wx, wy) = (cx.rem_euclid(period), cy.rem_euclid(period));
            let jitter = Vec2::new(hash(wx, wy, seed), hash(wx, wy, seed + 7));
            let q = Vec2::new(cx as f32, cy as f32) + 0.15 + 0.7 * jitter;
            let d = (q - p).length();
            if d < best.0 {
                best = (d, hash(wx, wy, seed + 13));
            }
        }
    }
    best
}

// ---------------------------------------------------------------------------------------------
// Images

/// A field sampled at pixel centres, uv in [0, 1)² with v up (row 0 is the top of the image).
fn sample<T>(size: u32, f: impl Fn(Vec2) -> T) -> Vec<T> {
    let mut out = Vec::with_capacity((size * size) as usize);
    for y in 0..size {
        for x in 0..size {
            let uv = Vec2::new(
                (x as f32 + 0.5) / size as f32,
                1.0 - (y as f32 + 0.5) / size as f32,
            );
            out.push(f(uv));
        }
    }
    out
}

fn to_byte(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

fn png_rgb(size: u32, pixels: &[Vec3]) -> Vec<u8> {
    let raw: Vec<u8> = pixels
        .iter()
        .flat_map(|c| [to_byte(c.x), to_byte(c.y), to_byte(c.z)])
        .collect();
    encode(image::DynamicImage::ImageRgb8(
        image::RgbImage::from_raw(size, size, raw).expect("sized"),
    ))
}

fn png_grey(size: u32, pixels: &[f32]) -> Vec<u8> {
    let raw: Vec<u8> = pixels.iter().map(|&v| to_byte(v)).collect();
    encode(image::DynamicImage::ImageLuma8(
        image::GrayImage::from_raw(size, size, raw).expect("sized"),
    ))
}

fn encode(img: image::DynamicImage) -> Vec<u8> {
    let mut bytes = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new_with_quality(
        &mut bytes,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    );
    img.write_with_encoder(encoder)
        .expect("encoding to memory cannot fail");
    bytes
}

/// A tangent-space normal map from a tiling height field (heights in texture-width units × `strength`).
fn normal_map(size: u32, height: &[f32], strength: f32) -> Vec<Vec3> {
    let n = size as i32;
    let h = |x: i32, y: i32| height[(y.rem_euclid(n) * n + x.rem_euclid(n)) as usize];
    let mut out = Vec::with_capacity(height.len());
    for y in 0..n {
        for x in 0..n {
            // Row y grows downwards, v upwards: dh/dv = -(dh/dy).
            let dhdu = (h(x + 1, y) - h(x - 1, y)) * 0.5 * size as f32 * strength;
            let dhdv = -(h(x, y + 1) - h(x, y - 1)) * 0.5 * size as f32 * strength;
            let nrm = Vec3::new(-dhdu, -dhdv, 1.0).normalize();
            out.push(nrm * 0.5 + 0.5);
        }
    }
    out
}

fn srgb(c: Vec3) -> Vec3 {
    c.map(|v| crate::color::linear_to_srgb(v as f64) as f32)
}

// ---------------------------------------------------------------------------------------------
// Materials

/// Stone floor tiles: 4 x 4 tiles per texture with grout between them.
fn floor_maps() -> Vec<(&'static str, Vec<u8>)> {
    let tiles = 4.0;
    let grout = 0.035; // in tile units
    let tile = |uv: Vec2| {
        let t = uv * tiles;
        let f = t - t.floor();
        let edge = f.x.min(1.0 - f.x).min(f.y).min(1.0 - f.y);
        let id = hash(t.x.floor() as i32, t.y.floor() as i32, 3);
        (edge, id)
    };
    let albedo = sample(BIG, |uv| {
        let (edge, id) = tile(uv);
        let n = fbm(uv, 8, 5, 11);
        let stone = Vec3::new(0.62, 0.57, 0.50) * (0.8 + 0.35 * id) * (0.8 + 0.4 * n);
        let g = Vec3::new(0.2, 0.19, 0.18);
        srgb(if edge < grout { g } else { stone })
    });
    let height = sample(BIG, |uv| {
        let (edge, _) = tile(uv);
        let bevel = smooth(((edge - grout * 0.5) / grout).clamp(0.0, 1.0));
        0.004 * bevel + 0.0008 * fbm(uv, 16, 4, 17)
    });
    let roughness = sample(SMALL, |uv| {
        let (edge, id) = tile(uv);
        if edge < grout {
            0.95
        } else {
            0.55 + 0.15 * id + 0.1 * fbm(uv, 8, 4, 19)
        }
    });
    vec![
        ("textures/floor_albedo.png", png_rgb(BIG, &albedo)),
        (
            "textures/floor_normal.png",
            png_rgb(BIG, &normal_map(BIG, &height, 1.0)),
        ),
        ("textures/floor_roughness.png", png_grey(SMALL, &roughness)),
    ]
}

/// Hammered copper: overlapping round dents (Worley cells), polished tops, rougher dents.
fn copper_maps() -> Vec<(&'static str, Vec<u8>)> {
    let dent = |uv: Vec2| {
        // The sphere's u runs twice as far as v: use twice the cells across u.
        let p = Vec2::new(uv.x * 24.0, uv.y * 12.0);
        let (d, _) = worley(p, 24, 5);
        (d / 0.75).min(1.0)
    };
    let height = sample(BIG, |uv| {
        let d = dent(uv);
        0.0012 * d * d + 0.00015 * fbm(uv, 32, 3, 23)
    });
    let roughness = sample(SMALL, |uv| {
        0.22 + 0.12 * dent(uv) + 0.08 * fbm(uv, 16, 4, 29)
    });
    vec![
        (
            "textures/copper_normal.png",
            png_rgb(BIG, &normal_map(BIG, &height, 1.0)),
        ),
        ("textures/copper_roughness.png", png_grey(SMALL, &roughness)),
    ]
}

/// Brushed steel: fine scratches along u (around the cylinder).
fn steel_maps() -> Vec<(&'static str, Vec<u8>)> {
    let height = sample(BIG, |uv| {
        let streak = value_noise(Vec2::new(uv.x * 4.0, uv.y * 256.0), 256, 31) * 0.6
            + value_noise(Vec2::new(uv.x * 8.0, uv.y * 512.0), 512, 37) * 0.4;
        0.00035 * streak
    });
    let roughness = sample(SMALL, |uv| {
        0.28 + 0.1 * value_noise(Vec2::new(uv.x * 2.0, uv.y * 128.0), 128, 41)
    });
    vec![
        (
            "textures/steel_normal.png",
            png_rgb(BIG, &normal_map(BIG, &height, 1.0)),
        ),
        ("textures/steel_roughness.png", png_grey(SMALL, &roughness)),
    ]
}

/// Wood: growth rings cut along the grain, warped by noise, with fibres along v.
fn wood_maps() -> Vec<(&'static str, Vec<u8>)> {
    let rings = |uv: Vec2| {
        let warp = fbm(Vec2::new(uv.x, uv.y * 0.25), 4, 4, 43);
        let r = (uv.x * 9.0 + warp * 3.0 + 0.3 * (uv.y * std::f32::consts::TAU).sin()).fract();
        let fibre = value_noise(Vec2::new(uv.x * 128.0, uv.y * 4.0), 128, 47);
        (r, fibre)
    };
    let albedo = sample(BIG, |uv| {
        let (r, fibre) = rings(uv);
        let late = smooth((r * 3.0 - 2.0).clamp(0.0, 1.0)); // the dark latewood band
        let light = Vec3::new(0.42, 0.24, 0.11);
        let dark = Vec3::new(0.16, 0.075, 0.03);
        srgb(light.lerp(dark, late * 0.85) * (0.85 + 0.3 * fibre))
    });
    let height = sample(BIG, |uv| {
        let (r, fibre) = rings(uv);
        let late = smooth((r * 3.0 - 2.0).clamp(0.0, 1.0));
        0.0006 * (1.0 - late) + 0.0003 * fibre
    });
    let roughness = sample(SMALL, |uv| {
        let (r, fibre) = rings(uv);
        let late = smooth((r * 3.0 - 2.0).clamp(0.0, 1.0));
        0.55 + 0.15 * late + 0.1 * fibre
    });
    vec![
        ("textures/wood_albedo.png", png_rgb(BIG, &albedo)),
        (
            "textures/wood_normal.png",
            png_rgb(BIG, &normal_map(BIG, &height, 1.0)),
        ),
        ("textures/wood_roughness.png", png_grey(SMALL, &roughness)),
    ]
}

/// Painted metal with chips through to the bare steel (metalness 0 on paint, 1 in the chips).
fn painted_maps() -> Vec<(&'static str, Vec<u8>)> {
    let chip = |uv: Vec2| {
        let n = fbm(Vec2::new(uv.x * 2.0, uv.y), 6, 5, 53);
        smooth(((n - 0.6) / 0.03).clamp(0.0, 1.0)) // 1 inside a chip
    };
    let albedo = sample(BIG, |uv| {
        let c = chip(uv);
        let paint = Vec3::new(0.02, 0.28, 0.2) * (0.9 + 0.2 * fbm(uv, 32, 3, 59));
        let steel = Vec3::new(0.55, 0.56, 0.57);
        srgb(paint.lerp(steel, c))
    });
    let metal = sample(BIG, chip);
    let roughness = sample(BIG, |uv| 0.42 - 0.12 * chip(uv) + 0.05 * fbm(uv, 32, 3, 61));
    let height = sample(BIG, |uv| {
        0.0008 * (1.0 - chip(uv)) + 0.0001 * fbm(uv, 64, 2, 67)
    });
    vec![
        ("textures/painted_albedo.png", png_rgb(BIG, &albedo)),
        ("textures/painted_metalness.png", png_grey(BIG, &metal)),
        ("textures/painted_roughness.png", png_grey(BIG, &roughness)),
        (
            "textures/painted_normal.png",
            png_rgb(BIG, &normal_map(BIG, &height, 1.0)),
        ),
    ]
}

/// Terracotta, a rough dielectric: a grainy surface.
fn clay_maps() -> Vec<(&'static str, Vec<u8>)> {
    let height = sample(SMALL, |uv| {
        0.0015 * fbm(Vec2::new(uv.x * 2.0, uv.y), 16, 4, 71)
    });
    vec![(
        "textures/clay_normal.png",
        png_rgb(SMALL, &normal_map(SMALL, &height, 1.0)),
    )]
}

// ---------------------------------------------------------------------------------------------

const SCENE_TOML: &str = r#"# The default scene of pbr-gl, written by `pbr-gl generate-assets` (src/assets.rs).
# A stone floor and five objects in materials the paper names: hammered copper, brushed steel,
# wood, painted metal chipped to bare metal, and terracotta (a rough dielectric).

[camera]
# The original program's arc-ball angles and field of view, moved back to frame the scene.
orbit = { theta = 45.0, phi = 35.264, distance = 9.5 }
target = [0.0, 0.3, 0.0]
fov_y = 35.0
near = 0.1
far = 100.0

[render]
width = 1024
height = 1024
exposure = 0.1
gamma = 2.2
ambient = "4d479b"
shadow_map_size = 1024

# The original's rig of 5 lights, colour e0bd91. Its radius grows from 7 to 9 with the scene,
# so the total intensity grows with it, 250 · (9/7)², to light the objects as brightly. The
# lights swing between 20° and 50° above the floor instead of ±45° around the horizon, which
# with a floor would put half of them underneath it.
[lights]
orbit = { count = 5, radius = 9.0, color = "e0bd91", intensity = 413.27, elevation = 35.0, swing = 15.0 }

[[object]]
name = "floor"
mesh = "meshes/floor.obj"
albedo = "textures/floor_albedo.png"
normal = "textures/floor_normal.png"
metalness = 0.0
roughness = "textures/floor_roughness.png"

[[object]]
name = "copper"
mesh = "meshes/sphere.obj"
albedo = [0.955, 0.638, 0.538]
normal = "textures/copper_normal.png"
metalness = 1.0
roughness = "textures/copper_roughness.png"
translate = [-0.2, 0.7, -1.6]
scale = 0.7

[[object]]
name = "steel"
mesh = "meshes/cylinder.obj"
albedo = [0.56, 0.57, 0.58]
normal = "textures/steel_normal.png"
metalness = 1.0
roughness = "textures/steel_roughness.png"
translate = [1.1, 0.45, -0.65]
rotate = [90.0, 70.0, 0.0]

[[object]]
name = "wood"
mesh = "meshes/crate.obj"
albedo = "textures/wood_albedo.png"
normal = "textures/wood_normal.png"
metalness = 0.0
roughness = "textures/wood_roughness.png"
translate = [-1.7, 0.5, -0.1]
rotate = [0.0, 25.0, 0.0]

[[object]]
name = "painted"
mesh = "meshes/sphere.obj"
albedo = "textures/painted_albedo.png"
normal = "textures/painted_normal.png"
metalness = "textures/painted_metalness.png"
roughness = "textures/painted_roughness.png"
translate = [0.3, 0.55, 0.9]
rotate = [0.0, 60.0, 0.0]
scale = 0.55

[[object]]
name = "terracotta"
mesh = "meshes/torus.obj"
albedo = [0.62, 0.24, 0.12]
normal = "textures/clay_normal.png"
metalness = 0.0
roughness = 0.9
translate = [-1.2, 0.22, 1.6]
rotate = [0.0, 0.0, 0.0]
"#;

/// Every file of the default scene, in a fixed order: (path relative to the scene folder, bytes).
pub fn default_scene_files() -> Vec<(&'static str, Vec<u8>)> {
    let header = "Generated by pbr-gl (src/assets.rs) for its default scene.";
    let obj = |m: MeshData| m.to_obj(header).into_bytes();
    let mut files = vec![
        ("scene.toml", SCENE_TOML.as_bytes().to_vec()),
        ("meshes/floor.obj", obj(MeshData::plane(7.0, 7.0, 2.0))),
        ("meshes/sphere.obj", obj(MeshData::uv_sphere(1.0, 64, 32))),
        (
            "meshes/cylinder.obj",
            obj(MeshData::capsule_cylinder(0.45, 1.3, 0.05, 64)),
        ),
        ("meshes/crate.obj", obj(MeshData::cuboid(Vec3::ONE))),
        ("meshes/torus.obj", obj(MeshData::torus(0.5, 0.22, 64, 32))),
    ];
    files.extend(floor_maps());
    files.extend(copper_maps());
    files.extend(steel_maps());
    files.extend(wood_maps());
    files.extend(painted_maps());
    files.extend(clay_maps());
    files
}

/// Writes every file of the default scene into `dir` (atomically, file by file).
pub fn write_default_scene(dir: &Path) -> Result<()> {
    for (name, bytes) in default_scene_files() {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| crate::Error::write(&path, e))?;
        }
        crate::output::write_atomic(&path, &bytes)?;
        log::info!("wrote {} ({} bytes)", path.display(), bytes.len());
    }
    Ok(())
}
