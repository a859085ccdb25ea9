//! Golden-image comparison by a perceptual metric: NVIDIA's FLIP (through `nv-flip`).
//!
//! `compare_with_golden` writes `NAME-diff.png` (FLIP's error map as a heat map) and
//! `NAME-actual.png` beside a golden `NAME.png` that fails. Goldens are written only when the
//! environment variable [`BLESS_VAR`] is `1`, never because one is missing.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Set to `1` to (re)write golden images instead of comparing.
pub const BLESS_VAR: &str = "PBR_GL_BLESS";

/// A limit on FLIP's per-pixel error (0 = identical … 1 = maximal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Threshold {
    /// The mean error must be at most this.
    Mean(f32),
    /// The given percentile (0..=1) of the errors must be at most `threshold`.
    Percentile {
        /// E.g. 0.99.
        percentile: f32,
        /// Largest allowed error at that percentile.
        threshold: f32,
    },
}

/// The thresholds the project's own golden tests use: mean ≤ 0.01 and 99th percentile ≤ 0.1.
pub const DEFAULT_THRESHOLDS: &[Threshold] = &[
    Threshold::Mean(0.01),
    Threshold::Percentile {
        percentile: 0.99,
        threshold: 0.1,
    },
];

/// Statistics of a FLIP error map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlipStats {
    /// Mean error.
    pub mean: f32,
    /// Median.
    pub p50: f32,
    /// 95th percentile.
    pub p95: f32,
    /// 99th percentile.
    pub p99: f32,
    /// Largest error.
    pub max: f32,
}

impl std::fmt::Display for FlipStats {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "FLIP mean {:.5}, p50 {:.5}, p95 {:.5}, p99 {:.5}, max {:.5}",
            self.mean, self.p50, self.p95, self.p99, self.max
        )
    }
}

fn rgb(img: &image::RgbaImage) -> Vec<u8> {
    img.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect()
}

/// Compares `test` with `reference` (same size): statistics, the percentile function, and
/// the error map as a heat map.
pub fn flip(
    reference: &image::RgbaImage,
    test: &image::RgbaImage,
) -> Result<(FlipStats, image::RgbImage, impl FnMut(f32) -> f32)> {
    if reference.dimensions() != test.dimensions() {
        return Err(Error::Invalid {
            what: "image size",
            message: format!(
                "reference is {:?} but the image is {:?}",
                reference.dimensions(),
                test.dimensions()
            ),
        });
    }
    let (w, h) = reference.dimensions();
    let r = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(reference));
    let t = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(test));
    let map = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let heat = map.apply_color_lut(&nv_flip::magma_lut());
    let heat = image::RgbImage::from_raw(w, h, heat.to_vec()).expect("FLIP keeps the size");
    let mut pool = nv_flip::FlipPool::from_image(&map);
    let stats = FlipStats {
        mean: pool.mean(),
        p50: pool.get_percentile(0.5, true),
        p95: pool.get_percentile(0.95, true),
        p99: pool.get_percentile(0.99, true),
        max: pool.max_value(),
    };
    Ok((stats, heat, move |p| pool.get_percentile(p, true)))
}

fn sibling(golden: &Path, suffix: &str) -> PathBuf {
    let stem = golden.file_stem().unwrap_or_default().to_string_lossy();
    golden.with_file_name(format!("{stem}-{suffix}.png"))
}

/// Compares `image` with the golden PNG at `golden` against every threshold (an empty list is an
/// error: a check that checks nothing cannot pass). With `PBR_GL_BLESS=1` it writes the golden
/// instead. On failure it writes `-diff.png` and `-actual.png` beside the golden.
pub fn compare_with_golden(
    image: &image::RgbaImage,
    golden: &Path,
    thresholds: &[Threshold],
) -> Result<FlipStats> {
    let golden_err = |message: String| Error::Golden {
        path: golden.to_path_buf(),
        message,
    };
    if thresholds.is_empty() {
        return Err(golden_err(
            "no thresholds given: nothing would be checked".into(),
        ));
    }
    if std::env::var(BLESS_VAR).as_deref() == Ok("1") {
        crate::output::write_png(golden, image)?;
        log::warn!("blessed {}", golden.display());
        return Ok(FlipStats {
            mean: 0.0,
            p50: 0.0,
            p95: 0.0,
            p99: 0.0,
            max: 0.0,
        });
    }
    let reference = match image::open(golden) {
        Ok(r) => r.into_rgba8(),
        Err(e) => {
            return Err(golden_err(format!(
                "cannot read the golden image ({e}). To create it, run with {BLESS_VAR}=1 and commit it"
            )))
        }
    };
    let (stats, heat, mut percentile) = flip(&reference, image)?;
    let mut failures = Vec::new();
    for t in thresholds {
        match *t {
            Threshold::Mean(m) if stats.mean > m => {
                failures.push(format!("mean {:.5} > {m}", stats.mean))
            }
            Threshold::Percentile {
                percentile: p,
                threshold,
            } => {
                let v = percentile(p);
                if v > threshold {
                    failures.push(format!("p{} {v:.5} > {threshold}", p * 100.0))
                }
            }
            _ => {}
        }
    }
    log::info!("{}: {stats}", golden.display());
    if failures.is_empty() {
        return Ok(stats);
    }
    let diff = sibling(golden, "diff");
    let actual = sibling(golden, "actual");
    crate::output::write_png_rgb(&diff, &heat)?;
    crate::output::write_png(&actual, image)?;
    Err(golden_err(format!(
        "differs from the golden image: {} ({stats}). Heat map: {}; this render: {}. \
         If the change is intended, rerun with {BLESS_VAR}=1 and commit the new golden.",
        failures.join(", "),
        diff.display(),
        actual.display()
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_pass_and_different_ones_fail_with_a_diff() {
        let dir = tempfile::tempdir().unwrap();
        let golden = dir.path().join("g.png");
        let a = image::RgbaImage::from_fn(32, 32, |x, y| {
            image::Rgba([(x * 8) as u8, (y * 8) as u8, 128, 255])
        });
        crate::output::write_png(&golden, &a).unwrap();
        let s = compare_with_golden(&a, &golden, DEFAULT_THRESHOLDS).unwrap();
        assert!(s.max < 1e-6, "{s}");
        let mut b = a.clone();
        for y in 8..24 {
            for x in 8..24 {
                b.put_pixel(x, y, image::Rgba([255, 255, 255, 255]));
            }
        }
        let e = compare_with_golden(&b, &golden, DEFAULT_THRESHOLDS)
            .unwrap_err()
            .to_string();
        assert!(e.contains("differs"), "{e}");
        assert!(dir.path().join("g-diff.png").exists());
        assert!(dir.path().join("g-actual.png").exists());
        assert!(compare_with_golden(&a, &golden, &[]).is_err());
        let missing = compare_with_golden(&a, &dir.path().join("none.png"), DEFAULT_THRESHOLDS);
        assert!(missing.unwrap_err().to_string().contains(BLESS_VAR));
    }
}
