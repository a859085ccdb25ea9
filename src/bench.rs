//! Benchmarks: frame and per-pass times, measured with `glFinish` and wall clock (timer queries
//! are wrong on llvmpipe). Figures are medians of repeated frames; compare within one run.

use crate::error::Result;
use crate::render::{PassTimes, Renderer, View};
use crate::scene::{ColorMap, Material, MeshData, Object, OrbitRig, ScalarMap, Scene, Transform};
use glam::Vec3;
use std::sync::Arc;

/// Median, minimum and maximum of a set of samples, in milliseconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stat {
    /// Median.
    pub median: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

impl Stat {
    fn of(samples: &mut [f64]) -> Stat {
        samples.sort_by(|a, b| a.total_cmp(b));
        let n = samples.len();
        let median = if n % 2 == 1 {
            samples[n / 2]
        } else {
            (samples[n / 2 - 1] + samples[n / 2]) / 2.0
        };
        Stat {
            median: median * 1e3,
            min: samples[0] * 1e3,
            max: samples[n - 1] * 1e3,
        }
    }
}

/// One configuration's figures.
#[derive(Clone, Debug)]
pub struct Row {
    /// Image side.
    pub size: u32,
    /// Number of lights.
    pub lights: usize,
    /// Whole frame (G-buffer, ambient, shadows, lighting, tone map).
    pub frame: Stat,
    /// G-buffer pass.
    pub gbuffer: Stat,
    /// Ambient pass.
    pub ambient: Stat,
    /// All shadow passes.
    pub shadow: Stat,
    /// All lighting passes.
    pub lighting: Stat,
    /// Tone map.
    pub tonemap: Stat,
}

/// Renders `view` `frames` times (after one warm-up frame) and returns the pass statistics.
pub fn measure(
    renderer: &mut Renderer,
    scene: &crate::GpuScene,
    view: &View,
    frames: u32,
) -> Result<Row> {
    let mut all: Vec<PassTimes> = Vec::new();
    for i in 0..=frames {
        let mut t = PassTimes::default();
        renderer.draw_timed(scene, view, Some(&mut t))?;
        let start = std::time::Instant::now();
        renderer.tonemap(&view.settings)?;
        // SAFETY: glFinish has no preconditions.
        unsafe { glow::HasContext::finish(&**renderer.gl()) };
        t.tonemap = start.elapsed().as_secs_f64();
        if i > 0 {
            all.push(t);
        }
    }
    let stat = |f: fn(&PassTimes) -> f64| Stat::of(&mut all.iter().map(f).collect::<Vec<_>>());
    Ok(Row {
        size: view.settings.width,
        lights: view.lights.len(),
        frame: stat(|t| t.total()),
        gbuffer: stat(|t| t.gbuffer),
        ambient: stat(|t| t.ambient),
        shadow: stat(|t| t.shadow),
        lighting: stat(|t| t.lighting),
        tonemap: stat(|t| t.tonemap),
    })
}

/// The view of `scene` at `size`² with `lights` lights of the original's rig (the scene's own
/// rig if it has one, re-counted).
pub fn view_with(scene: &Scene, size: u32, lights: u32) -> View {
    let mut settings = scene.render;
    settings.width = size;
    settings.height = size;
    let rig = OrbitRig {
        count: lights,
        ..scene.orbit.unwrap_or_default()
    };
    View {
        camera: scene.camera,
        settings,
        lights: rig.lights(0.0),
    }
}

/// A floor of `n` x `n` square tiles covering `coverage` of a square view seen from straight
/// above, as one object, or as one object per tile: the same pixels either way.
pub fn tiles_scene(n: u32, coverage: f32, split: bool) -> Scene {
    let mut scene = Scene::default();
    scene.camera.theta_deg = 90.0;
    scene.camera.phi_deg = 90.0;
    scene.camera.distance = 10.0;
    // Half the view's width at the target: tan(fov/2) * distance.
    let half = (scene.camera.fov_y_deg.to_radians() / 2.0).tan() * scene.camera.distance;
    let side = 2.0 * half * coverage.sqrt();
    let tile = side / n as f32;
    let material = Material {
        albedo: ColorMap::Constant([0.6, 0.5, 0.4]),
        normal: None,
        metalness: ScalarMap::Constant(0.0),
        roughness: ScalarMap::Constant(0.5),
    };
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    let mut objects = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let c = Vec3::new(
                -side / 2.0 + (i as f32 + 0.5) * tile,
                0.0,
                -side / 2.0 + (j as f32 + 0.5) * tile,
            );
            if split {
                objects.push(Object {
                    name: format!("tile {i},{j}"),
                    mesh: Arc::new(MeshData::plane(tile, tile, 1.0)),
                    material: material.clone(),
                    transform: Transform {
                        translate: c,
                        ..Transform::default()
                    },
                });
            } else {
                let base = positions.len() as u32;
                for (dx, dz) in [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
                    positions.push([c.x + dx * tile / 2.0, 0.0, c.z + dz * tile / 2.0]);
                }
                indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
    }
    if !split {
        let mesh = MeshData::from_triangles("tiles", positions, None, None, indices)
            .expect("tiles are a valid mesh");
        objects.push(Object {
            name: "tiles".into(),
            mesh: Arc::new(mesh),
            material,
            transform: Transform::default(),
        });
    }
    scene.objects = objects;
    scene
}

/// The least-squares slope of `y` against `x` (ms per light).
pub fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if points.len() < 2 {
        return f64::NAN;
    }
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let cov: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let var: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    cov / var
}

/// An SVG line plot: one line per series of (x, y) points, with axes, ticks and a legend.
pub fn svg_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> String {
    use std::fmt::Write;
    let (w, h, left, right, top, bottom) = (640.0, 400.0, 70.0, 150.0, 40.0, 50.0);
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.1.iter().copied()).collect();
    let x_max = all.iter().map(|p| p.0).fold(1.0, f64::max);
    let y_max = all.iter().map(|p| p.1).fold(1.0, f64::max) * 1.1;
    let px = |x: f64| left + x / x_max * (w - left - right);
    let py = |y: f64| h - bottom - y / y_max * (h - top - bottom);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="22" font-size="15" text-anchor="middle">{title}</text>"#,
        (left + w - right) / 2.0
    );
    let (x0, y0, x1, y1) = (px(0.0), py(0.0), px(x_max), py(y_max));
    let _ = writeln!(
        s,
        r#"<path d="M{x0},{y1} L{x0},{y0} L{x1},{y0}" stroke="black" fill="none"/>"#
    );
    for i in 0..=5 {
        let (xv, yv) = (x_max * i as f64 / 5.0, y_max * i as f64 / 5.0);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{:.0}</text>"#,
            px(xv),
            y0 + 18.0,
            xv
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="end">{:.0}</text>"#,
            x0 - 6.0,
            py(yv) + 4.0,
            yv
        );
        let _ = writeln!(
            s,
            r##"<path d="M{x0},{} L{x1},{}" stroke="#ddd"/>"##,
            py(yv),
            py(yv)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{x_label}</text>"#,
        (x0 + x1) / 2.0,
        h - 12.0
    );
    let _ = writeln!(
        s,
        r#"<text x="18" y="{}" text-anchor="middle" transform="rotate(-90 18 {})">{y_label}</text>"#,
        (y0 + y1) / 2.0,
        (y0 + y1) / 2.0
    );
    let colours = [
        "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
    ];
    for (k, (name, points)) in series.iter().enumerate() {
        let c = colours[k % colours.len()];
        let d: Vec<String> = points
            .iter()
            .map(|p| format!("{:.1},{:.1}", px(p.0), py(p.1)))
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline points="{}" stroke="{c}" stroke-width="2" fill="none"/>"#,
            d.join(" ")
        );
        for p in points {
            let _ = writeln!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{c}"/>"#,
                px(p.0),
                py(p.1)
            );
        }
        let ly = top + 10.0 + 20.0 * k as f64;
        let _ = writeln!(
            s,
            r#"<path d="M{},{ly} L{},{ly}" stroke="{c}" stroke-width="2"/><text x="{}" y="{}">{name}</text>"#,
            w - right + 10.0,
            w - right + 30.0,
            w - right + 36.0,
            ly + 4.0
        );
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_and_stats() {
        assert!((slope(&[(1.0, 3.0), (5.0, 11.0), (10.0, 21.0)]) - 2.0).abs() < 1e-12);
        let s = Stat::of(&mut [3.0, 1.0, 2.0]);
        assert_eq!((s.median, s.min, s.max), (2000.0, 1000.0, 3000.0));
        let svg = svg_plot("t", "x", "y", &[("a".into(), vec![(1.0, 2.0), (2.0, 3.0)])]);
        assert!(
            svg.starts_with("<svg")
                && svg.contains("polyline")
                && svg.trim_end().ends_with("</svg>")
        );
    }
}
