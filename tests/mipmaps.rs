//! Uploaded maps get their mip chains from the CPU (`gl::half_level`, a 2 x 2 box): what the GPU
//! holds is exactly that chain, and how far the driver's own `glGenerateMipmap` chain is from it
//! is measured (it is not used: on llvmpipe it costs a shader compile per format at start-up).

mod common;

use pbr_gl::gl::{half_level, Texture, TextureDesc};

#[test]
fn the_uploaded_chain_is_the_box_filter_and_the_drivers_is_measured() {
    let mut r = common::renderer();
    let gl = r.renderer().gl().clone();
    let (w, h) = (64u32, 64u32);
    // A normal-map-like RGB8 image: smooth variation plus fine detail.
    let data: Vec<u8> = (0..w * h * 3)
        .map(|i| {
            let (x, y, c) = ((i / 3) % w, (i / 3) / w, i % 3);
            (128.0 + 60.0 * ((x as f32 * 0.7 + c as f32).sin() * (y as f32 * 0.45).cos())) as u8
        })
        .collect();
    let desc = TextureDesc {
        mipmaps: true,
        filter: glow::LINEAR,
        ..TextureDesc::target(glow::RGB8, glow::RGB, glow::UNSIGNED_BYTE, w, h)
    };
    let t = Texture::new(&gl, desc, Some(&data)).unwrap();
    let (mut want, mut ww, mut wh) = (data.clone(), w, h);
    let mut box_levels = Vec::new();
    for level in 1..=6 {
        (want, ww, wh) = half_level(&want, ww, wh, glow::RGB, glow::UNSIGNED_BYTE);
        let (got, gw, gh) = t.read_level_u8(level, glow::RGB, 3);
        assert_eq!((gw, gh), (ww, wh));
        assert_eq!(got, want, "level {level} is the box filter's");
        box_levels.push(want.clone());
    }
    t.generate_mipmaps_on_gpu();
    for (i, want) in box_levels.iter().enumerate() {
        let (got, _, _) = t.read_level_u8(i as u32 + 1, glow::RGB, 3);
        let diffs: Vec<i32> = got
            .iter()
            .zip(want)
            .map(|(a, b)| *a as i32 - *b as i32)
            .collect();
        let worst = diffs.iter().map(|d| d.abs()).max().unwrap_or(0);
        let mean = diffs.iter().sum::<i32>() as f64 / diffs.len() as f64;
        eprintln!(
            "level {}: the driver's chain against the box: worst {worst} (of 255), mean signed {mean:.3}",
            i + 1
        );
    }
}
