//! The disk cache of precomputed environments (src/cache.rs): a render whose environment was
//! read from the cache is the render that computed it, bit for bit in the luminance buffer,
//! for a generated environment, a map with a sun and one without; what is drawn is what the
//! entry holds (an entry altered on purpose changes the render as it should); a damaged entry
//! is computed again and replaced.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use pbr_gl::cache::{self, Cache};
use pbr_gl::render::View;
use pbr_gl::scene::environment::{EnvImage, EnvSource, Environment};
use pbr_gl::scene::{MeshData, Transform};
use std::path::{Path, PathBuf};

/// Two spheres (a rough metal, a smooth dielectric) under `source`.
fn scene_under(source: EnvSource) -> pbr_gl::Scene {
    let mut s = empty_scene(48);
    s.camera.distance = 5.0;
    for (i, (metal, roughness)) in [(1.0, 0.3), (0.0, 0.1)].into_iter().enumerate() {
        s.objects.push(constant_object(
            "sphere",
            MeshData::uv_sphere(1.0, 48, 24),
            [0.9, 0.6, 0.3],
            metal,
            roughness,
            Transform {
                translate: Vec3::new(i as f32 * 2.2 - 1.1, 0.0, 0.0),
                ..Transform::default()
            },
        ));
    }
    s.environment = Some(Environment::new(source));
    s.render.ambient = Vec3::ZERO;
    s
}

/// A 64 x 32 sky: a blue gradient, with a sun far brighter than the rest when `sun`.
fn map(sun: bool) -> EnvSource {
    let towards = DVec3::new(0.3, 0.8, -0.5).normalize();
    EnvSource::Map(EnvImage::from_fn("test sky", 64, |d| {
        let sky = DVec3::new(0.2, 0.4, 0.9) * (0.5 + 0.5 * d.y.max(0.0)) + DVec3::splat(0.05);
        match sun && d.dot(towards) > 0.999 {
            true => DVec3::splat(5e4),
            false => sky,
        }
    }))
}

/// The frame's 8-bit image and luminance buffer (bits), rendered by a fresh renderer.
fn render(scene: &pbr_gl::Scene, cache: Cache) -> (Vec<u8>, Vec<u32>) {
    let mut r = renderer();
    r.renderer().set_cache(cache);
    let gpu = r.renderer().upload(scene).unwrap();
    let frame = r.renderer().render(&gpu, &View::of(scene, 0.0)).unwrap();
    let bits = frame
        .luminance
        .as_raw()
        .iter()
        .map(|v| v.to_bits())
        .collect();
    (frame.image.into_raw(), bits)
}

/// The cache's entries.
fn entries(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    files.sort();
    files
}

#[test]
fn a_render_from_the_cache_is_the_render_computed_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let sources = [
        ("the studio (generated)", EnvSource::Studio),
        ("a map with a sun", map(true)),
        ("a map without", map(false)),
    ];
    for (i, (name, source)) in sources.into_iter().enumerate() {
        let scene = scene_under(source);
        let computed = render(&scene, Cache::off());
        let first = render(&scene, Cache::at(dir.path()));
        assert_eq!(
            entries(dir.path()).len(),
            i + 1,
            "{name}: one entry written"
        );
        let cached = render(&scene, Cache::at(dir.path()));
        assert_eq!(
            entries(dir.path()).len(),
            i + 1,
            "{name}: read, not written again"
        );
        assert!(computed == first, "{name}: the render that wrote the entry");
        assert!(computed == cached, "{name}: the render that read it");
        assert!(computed.0.iter().any(|&b| b > 40), "{name}: something lit");
    }
}

#[test]
fn what_is_drawn_is_what_the_entry_holds() {
    // The entry's first field is the power of two its maps were divided by: doubled, the maps
    // are read as twice as bright, and so is every lit pixel — the render came from the entry.
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_under(map(false));
    let (_, computed) = render(&scene, Cache::at(dir.path()));
    let path = entries(dir.path()).pop().expect("an entry");
    let (key, mut payload) = cache::read_entry(&path).expect("a whole entry");
    let scale = f64::from_le_bytes(payload[..8].try_into().unwrap());
    payload[..8].copy_from_slice(&(scale * 2.0).to_le_bytes());
    cache::write_entry(&path, key, &payload).unwrap();
    let (_, doubled) = render(&scene, Cache::at(dir.path()));
    let (mut lit, mut worst) = (0, 0f32);
    let rgb = |bits: &[u32]| -> Vec<f32> {
        bits.chunks_exact(4)
            .flat_map(|t| t[..3].iter().map(|b| f32::from_bits(*b)))
            .collect()
    };
    for (a, b) in rgb(&computed).into_iter().zip(rgb(&doubled)) {
        if a > 1e-3 {
            lit += 1;
            worst = worst.max((b / (2.0 * a) - 1.0).abs());
        }
    }
    assert!(lit > 1000, "{lit} lit channels");
    assert!(worst < 1e-5, "doubled, within rounding: worst {worst}");
}

#[test]
fn a_damaged_entry_is_computed_again_and_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_under(EnvSource::Studio);
    let computed = render(&scene, Cache::off());
    render(&scene, Cache::at(dir.path()));
    let path = entries(dir.path()).pop().expect("an entry");
    let whole = std::fs::read(&path).unwrap();
    for damaged in [whole[..whole.len() / 2].to_vec(), b"not an entry".to_vec()] {
        std::fs::write(&path, damaged).unwrap();
        assert!(render(&scene, Cache::at(dir.path())) == computed);
        assert_eq!(
            std::fs::read(&path).unwrap(),
            whole,
            "the entry written again, whole"
        );
    }
    // A folder that cannot be written: computed, no error.
    let file = dir.path().join("a file");
    std::fs::write(&file, b"").unwrap();
    assert!(render(&scene, Cache::at(file.join("cache"))) == computed);
}
