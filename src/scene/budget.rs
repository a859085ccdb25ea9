//! The memory budget of a scene: every texture map (its decoding on the CPU and its texture on
//! the GPU), every mesh, the shadow maps and the render targets at the chosen size, added up and
//! refused over [`MEMORY_BUDGET`] with the biggest items named — before an image is decoded,
//! from its header, so that a small file declaring a huge image costs nothing.

use super::{ImageData, Pixels, RenderSettings, Scene};
use crate::error::{Error, Result};

/// The most memory a scene may need, in bytes: 4 GiB.
pub const MEMORY_BUDGET: u64 = 4 << 30;

/// Bytes per pixel that loading and uploading a map needs at its peak: the decoder's buffer,
/// the selected channels, the upload's flipped copy, the driver's RGBA copy of an RGB upload,
/// and the GPU texture with its mip chain (4/3; drivers keep RGB as RGBA). 8-bit maps stay
/// 8-bit; 16-bit ones go through floats.
pub fn image_cost(width: u32, height: u32, rgb: bool, sixteen: bool) -> u64 {
    let px = width as u64 * height as u64;
    let per_px = match (rgb, sixteen) {
        (true, false) => 4 + 3 + 3 + 4 + 6, // RGBA8 decode, RGB8, flipped, driver, RGBA8 + mips
        (true, true) => 8 + 6 + 12 + 16,    // RGBA16, RGB16, f32, RGB16F as RGBA + mips
        (false, false) => 4 + 1 + 1 + 2,    // RGBA8 decode, R8, flipped, R8 + mips
        (false, true) => 8 + 2 + 4 + 3,
    };
    px * per_px
}

/// [`image_cost`] of a decoded map.
pub fn map_cost(img: &ImageData) -> u64 {
    let (rgb, sixteen) = match *img.pixels {
        Pixels::R8(_) => (false, false),
        Pixels::R16(_) => (false, true),
        Pixels::Rgb8(_) => (true, false),
        Pixels::Rgb16(_) => (true, true),
    };
    image_cost(img.width, img.height, rgb, sixteen)
}

/// Everything the scene needs memory for, named, in bytes (maps shared by objects once).
pub fn items(scene: &Scene) -> Vec<(String, u64)> {
    let mut items: Vec<(String, u64)> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for o in &scene.objects {
        for img in o.material.images() {
            if seen.insert(img.name.clone()) {
                items.push((img.name.display().to_string(), map_cost(img)));
            }
        }
        if seen.insert(o.mesh.name.clone()) {
            let bytes = o.mesh.positions.len() as u64 * 48 * 2 + o.mesh.indices.len() as u64 * 8;
            items.push((o.mesh.name.display().to_string(), bytes));
        }
    }
    items.extend(render_targets(&scene.render));
    if let Some(env) = &scene.environment {
        // On the GPU, RGBA16F with mips: the map's chain at its power-of-two width, and the
        // prefiltered chain at half that (at most 1024 wide).
        let w = (env.source.width().next_power_of_two()).clamp(64, 4096) as u64;
        let f = (w / 2).min(1024);
        items.push((
            format!("the environment's maps ({w} wide)"),
            (w * w / 2 + f * f / 2) * 8 * 4 / 3,
        ));
    }
    let mut sizes: Vec<u32> = scene
        .lights_at(0.0)
        .iter()
        .filter(|l| l.shadow)
        .map(|l| l.shadow_map_size.unwrap_or(scene.render.shadow.map_size))
        .collect();
    let shadowed = sizes.len();
    sizes.sort_unstable();
    sizes.dedup();
    for side in sizes {
        // One reused map and cube map (six faces) per size, and the single-pass array: a layer
        // a shadowed light, as many as a loop pass takes at that size.
        let layers = shadowed.min(super::loop_batch(side)) as u64;
        let side = side as u64;
        items.push((
            format!("shadow maps of {side}² (a map, a cube and an array of {layers})"),
            side * side * 4 * (1 + 6 + layers),
        ));
    }
    items
}

/// The render targets of a frame at `r`'s size, supersampled as it says: layers a, b
/// (RGBA32F), c (RGBA16F), depth-stencil, luminance (RGBA32F), SSAO's buffers, the fused
/// frame's target (RGBA16F samples when supersampled) — at most 84 bytes a sample — and the
/// 8-bit output and a teaching view's at the image's size.
pub fn render_targets(r: &RenderSettings) -> Vec<(String, u64)> {
    let k = r.aa.factor() as u64;
    let px = r.width as u64 * r.height as u64;
    let what = match k {
        1 => format!("render targets at {}x{}", r.width, r.height),
        _ => format!(
            "render targets at {}x{} ({k}x{k} supersampled: {}x{})",
            r.width,
            r.height,
            r.width as u64 * k,
            r.height as u64 * k
        ),
    };
    vec![(what, px * k * k * 84 + px * 8)]
}

/// Refuses `items` (plus `extra`, an item about to be loaded) over the budget, naming the
/// three biggest.
pub fn check(mut items: Vec<(String, u64)>, extra: Option<(String, u64)>) -> Result<(), String> {
    items.extend(extra);
    let total: u64 = items.iter().map(|(_, b)| b).sum();
    if total <= MEMORY_BUDGET {
        return Ok(());
    }
    items.sort_by_key(|(_, bytes)| std::cmp::Reverse(*bytes));
    let biggest: Vec<String> = items
        .iter()
        .take(3)
        .map(|(n, b)| format!("{n} ({} MiB)", b.div_ceil(1 << 20)))
        .collect();
    Err(format!(
        "needs about {} MiB, over the budget of {} MiB; the biggest: {}. Scale the maps down or \
         render smaller",
        total.div_ceil(1 << 20),
        MEMORY_BUDGET >> 20,
        biggest.join(", ")
    ))
}

/// Checks the whole scene against the budget.
pub fn check_scene(scene: &Scene) -> Result<()> {
    check(items(scene), None).map_err(|message| Error::Invalid {
        what: "scene",
        message,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_huge_declared_image_is_over_budget_and_named() {
        let e = check(
            Vec::new(),
            Some(("huge.png".into(), image_cost(16384, 16384, true, false))),
        )
        .unwrap_err();
        assert!(
            e.contains("huge.png") && e.contains("over the budget"),
            "{e}"
        );
        assert!(check(
            Vec::new(),
            Some(("ok.png".into(), image_cost(4096, 4096, true, false)))
        )
        .is_ok());
        let mut s = Scene::default();
        s.render.width = 16384;
        s.render.height = 16384;
        let e = check_scene(&s).unwrap_err().to_string();
        assert!(e.contains("render targets at 16384x16384"), "{e}");
    }
}
