//! The paper's central claim, made measurable: "wood looks like wood, copper looks like copper
//! ... regardless of what color lights we choose" — against Phong. On the CPU mirrors of the
//! two lighting models (each checked against the GPU, pixel by pixel, in tests/shading.rs) and
//! on the consistency figure the program draws.

use glam::DVec3;
use pbr_gl::reference::brdf;

const COPPER: DVec3 = DVec3::new(0.955, 0.638, 0.538);

/// The light reflected towards the eye in the mirror configuration at `angle` from the normal
/// (light and eye on either side, equal angles): (PBR's specular lobe, Phong's), per unit light.
fn mirror_highlight(angle_deg: f64, albedo: DVec3, metal: f64, rough: f64) -> (DVec3, DVec3) {
    let a = angle_deg.to_radians();
    let n = DVec3::Z;
    let v = DVec3::new(a.sin(), 0.0, a.cos());
    let l = DVec3::new(-a.sin(), 0.0, a.cos());
    let (_, pbr) = brdf::surface_shading_lobes(n, v, l, albedo, metal, rough);
    let (_, phong) = brdf::phong_shading(n, v, l, albedo, metal, rough);
    (pbr, phong)
}

fn hue(c: DVec3) -> DVec3 {
    c / c.max_element()
}

/// Under a saturated coloured light, both models give a metal's highlight the product of the
/// light's and the metal's colour at normal incidence (the conversion puts F0 in Phong's
/// specular colour). Towards grazing, PBR's Fresnel drives copper's reflection to the light's
/// own colour, as real metals do; Phong keeps copper's tint at every angle.
#[test]
fn copper_highlights_whiten_at_grazing_angles_only_under_pbr() {
    let light = DVec3::new(1.0, 0.2, 0.2);
    let (pbr0, phong0) = mirror_highlight(5.0, COPPER, 1.0, 0.3);
    let want = hue(light * COPPER);
    assert!(
        (hue(pbr0 * light) - want).abs().max_element() < 0.02,
        "PBR at 5°: {}",
        hue(pbr0 * light)
    );
    assert!(
        (hue(phong0 * light) - want).abs().max_element() < 1e-9,
        "Phong at 5°"
    );
    let (pbr, phong) = mirror_highlight(85.0, COPPER, 1.0, 0.3);
    let (pbr_gb, phong_gb) = (pbr.y / pbr.x, phong.y / phong.x);
    eprintln!(
        "copper's green/red at 85°: PBR {pbr_gb:.3} (white light: 1), Phong {phong_gb:.3} (copper's own {:.3})",
        COPPER.y / COPPER.x
    );
    assert!(
        pbr_gb > 0.85,
        "PBR's Fresnel whitens copper at grazing: {pbr_gb}"
    );
    assert!(
        (phong_gb - COPPER.y / COPPER.x).abs() < 1e-9,
        "Phong keeps copper's tint: {phong_gb}"
    );
}

/// A dielectric's highlight takes the light's colour in both models; but PBR's grows towards
/// grazing angles (Fresnel, 0.04 → 0.41 at 80°, and the microfacet model's 1/(4 n·v n·l)),
/// Phong's stays the same at every angle — so wood or stone seen at a grazing angle under a
/// coloured light is dominated by the light's colour only under PBR.
#[test]
fn a_dielectrics_highlight_rises_at_grazing_angles_only_under_pbr() {
    let wood = DVec3::new(0.45, 0.28, 0.14);
    let (pbr0, phong0) = mirror_highlight(5.0, wood, 0.0, 0.3);
    let (pbr, phong) = mirror_highlight(80.0, wood, 0.0, 0.3);
    // Normalised per unit NoL, so the angle's cosine does not hide the ratio.
    let (c0, c) = (5f64.to_radians().cos(), 80f64.to_radians().cos());
    let rise_pbr = (pbr.x / c) / (pbr0.x / c0);
    let rise_phong = (phong.x / c) / (phong0.x / c0);
    eprintln!("dielectric highlight, 80° over 5°: PBR ×{rise_pbr:.2}, Phong ×{rise_phong:.2}");
    assert!(
        hue(pbr) == DVec3::ONE && hue(phong) == DVec3::ONE,
        "white (the light's) specular"
    );
    assert!(rise_pbr > 3.0, "PBR's Fresnel: ×{rise_pbr}");
    assert!(
        (rise_phong - 1.0).abs() < 0.05,
        "Phong: the same at every angle, ×{rise_phong}"
    );
}

/// The figure the docs show: `pbr-gl figure consistency` draws a grid of 2 rows x 5 light
/// colours, each cell a render, the copper sphere's highlight following the light colour in
/// both rows.
#[test]
fn the_consistency_figure_is_drawn() {
    let mut hr = pbr_gl::HeadlessRenderer::new(pbr_gl::DeviceChoice::Software).unwrap();
    let scene = pbr_gl::Scene::default_scene().unwrap();
    let fig = pbr_gl::figure::consistency(&mut hr, &scene, 64).unwrap();
    let cols = pbr_gl::figure::LIGHT_COLOURS.len() as u32;
    assert_eq!(fig.width(), 64 + cols * (64 + 4));
    assert_eq!(fig.height(), 16 + 2 * (64 + 4));
    // The red column is redder than the green column, in both rows.
    let mean = |col: u32, row: u32| {
        let (x0, y0) = (64 + col * 68, 16 + row * 68);
        let mut m = [0f64; 3];
        for y in y0..y0 + 64 {
            for x in x0..x0 + 64 {
                let p = fig.get_pixel(x, y);
                for c in 0..3 {
                    m[c] += p[c] as f64;
                }
            }
        }
        m
    };
    for row in 0..2 {
        let (red, green) = (mean(3, row), mean(4, row));
        assert!(
            red[0] / red[1] > green[0] / green[1] * 1.5,
            "row {row}: {red:?} vs {green:?}"
        );
    }
}
