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

/// Texture LOD in the paper's G-buffer layout, where the fullscreen passes take the uv's change
/// per pixel from neighbouring G-buffer texels: a checkered floor tiled 40 times, seen at a
/// grazing angle (minified), and a checkered sphere (its u seam), lit by a flat ambient only.
/// Against an 8 x 8 supersampled reference, the paper's layout must be as close as the
/// material layer (hardware derivatives in the G-buffer pass) and far closer than the same
/// floor without mipmaps, which aliases into dots.
#[test]
fn minified_and_seamed_maps_get_their_mip_levels_in_the_paper_layout() {
    let dir = tempfile::tempdir().unwrap();
    let checker = image::RgbImage::from_fn(64, 64, |x, y| {
        if (x / 8 + y / 8) % 2 == 0 {
            image::Rgb([230, 230, 230])
        } else {
            image::Rgb([20, 20, 20])
        }
    });
    checker.save(dir.path().join("checker.png")).unwrap();
    std::fs::write(
        dir.path().join("floor.obj"),
        pbr_gl::scene::MeshData::plane(40.0, 40.0, 40.0).to_obj(""),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("ball.obj"),
        pbr_gl::scene::MeshData::uv_sphere(0.6, 48, 24).to_obj(""),
    )
    .unwrap();
    let toml = "[render]\nwidth = 160\nheight = 120\nambient = [1.0, 1.0, 1.0]\nexposure = 1.0\ntonemap = \"linear\"\n\
                [camera]\neye = [0.0, 0.8, 4.0]\ntarget = [0.0, 0.3, -4.0]\nfov_y = 45.0\n\
                [[object]]\nmesh = \"floor.obj\"\nalbedo = \"checker.png\"\n\
                [[object]]\nmesh = \"ball.obj\"\nalbedo = \"checker.png\"\ntranslate = [0.9, 0.7, 1.0]\nrotate = [0.0, 180.0, 0.0]\n";
    let scene = pbr_gl::Scene::from_toml(toml, "lod.toml", dir.path()).unwrap();
    let mut r = common::renderer();
    let render = |r: &mut pbr_gl::HeadlessRenderer, s: &pbr_gl::Scene| {
        let f = r.render(s, 0.0).unwrap();
        f.image
    };
    let with = |f: &dyn Fn(&mut pbr_gl::Scene)| {
        let mut s = scene.clone();
        f(&mut s);
        s
    };
    use pbr_gl::scene::{Antialiasing, ColorMap, GBufferLayout};
    let reference = render(
        &mut r,
        &with(&|s| {
            s.render.aa = Antialiasing::Ssaa8;
            s.render.gbuffer = GBufferLayout::MaterialLayer;
        }),
    );
    let paper = render(&mut r, &scene);
    let layer = render(
        &mut r,
        &with(&|s| s.render.gbuffer = GBufferLayout::MaterialLayer),
    );
    let no_mips = render(
        &mut r,
        &with(&|s| {
            for o in &mut s.objects {
                if let ColorMap::Image(img) = &mut o.material.albedo {
                    img.sampling.min_mipmaps = None;
                }
            }
        }),
    );
    // Mean absolute difference from the reference, in 8-bit steps, over the whole image and
    // over the far half of the floor (the rows above the middle, below the horizon).
    let error = |img: &image::RgbaImage, rows: std::ops::Range<u32>| {
        let (mut sum, mut n) = (0.0f64, 0u32);
        for y in rows {
            for x in 0..img.width() {
                let (a, b) = (img.get_pixel(x, y), reference.get_pixel(x, y));
                sum += (0..3)
                    .map(|k| (a[k] as f64 - b[k] as f64).abs())
                    .sum::<f64>()
                    / 3.0;
                n += 1;
            }
        }
        sum / n as f64
    };
    let far = 30..60;
    let all = 0..120;
    let (p, l, m) = (
        (error(&paper, far.clone()), error(&paper, all.clone())),
        (error(&layer, far.clone()), error(&layer, all.clone())),
        (error(&no_mips, far.clone()), error(&no_mips, all.clone())),
    );
    eprintln!(
        "mean |difference| from SSAA8, far floor / whole image: paper layout {:.2} / {:.2}, material layer {:.2} / {:.2}, no mipmaps {:.2} / {:.2}",
        p.0, p.1, l.0, l.1, m.0, m.1
    );
    assert!(
        p.0 < 0.6 * m.0,
        "the far floor aliases: {p:?} vs no mipmaps {m:?}"
    );
    assert!(
        p.0 <= 1.25 * l.0 + 0.5,
        "far floor: {p:?} vs material layer {l:?}"
    );
    assert!(
        p.1 <= 1.25 * l.1 + 0.5,
        "whole image: {p:?} vs material layer {l:?}"
    );
}
