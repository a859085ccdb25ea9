//! Figures the program draws itself. `consistency` reproduces the paper's central claim —
//! "wood looks like wood, copper looks like copper, and steel looks like steel, regardless of
//! what color lights we choose" — as a grid: rows the paper's PBR and Blinn-Phong (with
//! parameters converted from the same materials, `brdf::phong_shading`), columns the same scene
//! under five light colours.

use crate::error::Result;
use crate::render::legend::draw_text;
use crate::scene::{hex_color, Scene, Shading};
use crate::HeadlessRenderer;
use glam::Vec3;

/// The light colours of the consistency figure, named as its column labels say.
pub const LIGHT_COLOURS: &[(&str, &str)] = &[
    ("white", "ffffff"),
    ("warm e0bd91", "e0bd91"),
    ("cool 91b4e0", "91b4e0"),
    ("red ff3020", "ff3020"),
    ("green 30ff40", "30ff40"),
];

/// `scene` with every light (fixed and the rig's) of colour `color`, its total light's
/// luminance kept (so a saturated colour is not simply darker).
pub fn with_light_colour(scene: &Scene, color: Vec3) -> Scene {
    let luma = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
    let mut s = scene.clone();
    for l in &mut s.lights {
        l.intensity *= luma(l.color) / luma(color).max(1e-6);
        l.color = color;
    }
    if let Some(rig) = &mut s.orbit {
        rig.intensity *= luma(rig.color) / luma(color).max(1e-6);
        rig.color = color;
    }
    s
}

/// The consistency figure: `cell`² renders of `scene`, rows PBR then Phong, one column per
/// light colour of [`LIGHT_COLOURS`], with labels.
pub fn consistency(
    hr: &mut HeadlessRenderer,
    scene: &Scene,
    cell: u32,
) -> Result<image::RgbaImage> {
    let (label_w, label_h, gap) = (64u32, 16u32, 4u32);
    let cols = LIGHT_COLOURS.len() as u32;
    let width = label_w + cols * (cell + gap);
    let height = label_h + 2 * (cell + gap);
    let mut out = image::RgbaImage::from_pixel(width, height, image::Rgba([24, 24, 28, 255]));
    for (c, (name, _)) in LIGHT_COLOURS.iter().enumerate() {
        let x = label_w + c as u32 * (cell + gap);
        draw_text(&mut out, x as i64 + 2, 5, &name.to_uppercase(), 2);
    }
    for (r, (shading, name)) in [(Shading::Pbr, "PBR"), (Shading::Phong, "PHONG")]
        .iter()
        .enumerate()
    {
        let y = label_h + r as u32 * (cell + gap);
        draw_text(&mut out, 4, (y + cell / 2) as i64 - 5, name, 2);
        for (c, (_, hex)) in LIGHT_COLOURS.iter().enumerate() {
            let mut s = with_light_colour(scene, hex_color(hex).expect("a valid colour"));
            s.render.shading = *shading;
            s.render.width = cell;
            s.render.height = cell;
            let frame = hr.render(&s, 0.0)?;
            let x = label_w + c as u32 * (cell + gap);
            image::imageops::replace(&mut out, &frame.image, x as i64, y as i64);
        }
    }
    Ok(out)
}

/// The figures `pbr-gl figure` draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Figure {
    /// The paper's claim: PBR and Phong under five light colours.
    Consistency,
    /// Every tone mapper on a luminance ramp from 0.001 to 1000 (exposure 1, gamma 2.2).
    Tonemap,
}

/// A ramp of luminance from 10⁻³ to 10³ (log scale, left to right) through every tone mapper,
/// one band each, labelled, with decade ticks: the bytes of `tonemap::bytes` (the CPU mirror
/// the tests hold the GPU to, within one 8-bit step), exposure 1, white point 4, gamma 2.2.
pub fn tonemap_ramp(width: u32) -> image::RgbaImage {
    use crate::scene::ToneMapper;
    let (label_w, band, gap) = (112u32, 28u32, 4u32);
    let ops: Vec<ToneMapper> = ToneMapper::WORDS
        .iter()
        .map(|w| w.parse().expect("a listed word"))
        .collect();
    let height = 16 + ops.len() as u32 * (band + gap);
    let mut out =
        image::RgbaImage::from_pixel(label_w + width, height, image::Rgba([24, 24, 28, 255]));
    for d in 0..=6 {
        let x = label_w + (d as f32 / 6.0 * (width - 1) as f32) as u32;
        let label = format!("1e{}", d - 3);
        let w = label.len() as i64 * 8;
        let left = (x as i64 - w / 2).min((label_w + width) as i64 - w);
        draw_text(&mut out, left, 3, &label, 2);
    }
    for (row, op) in ops.iter().enumerate() {
        let y0 = 16 + row as u32 * (band + gap);
        draw_text(
            &mut out,
            4,
            (y0 + band / 2) as i64 - 5,
            &op.to_string().to_uppercase(),
            2,
        );
        for x in 0..width {
            let l = 10f64.powf(-3.0 + 6.0 * x as f64 / (width - 1) as f64);
            let [r, g, b] =
                crate::reference::tonemap::bytes(*op, glam::DVec3::splat(l), 1.0, 4.0, 2.2);
            for y in y0..y0 + band {
                out.put_pixel(label_w + x, y, image::Rgba([r, g, b, 255]));
            }
        }
    }
    out
}

/// Draws `figure` of `scene` (the default scene without one) headless on Mesa's software
/// device, and writes it to `out` (PNG, atomically).
pub fn write(figure: Figure, scene: Option<&std::path::Path>, out: &std::path::Path) -> Result<()> {
    crate::output::check_extension(out, "png", "--output")?;
    let image = match figure {
        Figure::Consistency => {
            let scene = match scene {
                Some(p) => Scene::load(p)?,
                None => Scene::default_scene()?,
            };
            let mut hr = HeadlessRenderer::new(crate::DeviceChoice::Software)?;
            consistency(&mut hr, &scene, 192)?
        }
        Figure::Tonemap => tonemap_ramp(512),
    };
    crate::output::write_render(out, &image, None)?;
    log::info!("wrote {}", out.display());
    Ok(())
}
