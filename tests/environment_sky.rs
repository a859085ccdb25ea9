//! Light from a real sky (the shared Poly Haven HDRIs: a sun half a degree in radius holding
//! 68% of the garden map's power, 78% of the pure sky's), against a brute-force reference
//! that shares none of the renderer's approximations: the paper's BRDF integrated per pixel
//! over the full-resolution map (piecewise constant, as the file holds it) by multiple
//! importance sampling — the map's texels drawn in proportion to their power, so the sun
//! converges, and the BRDF's lobes (GGX and cosine) — combined by the balance heuristic.
//!
//! The printed figures are docs/frame.md's; reproduce them with
//! `cargo test --release --test environment_sky -- --nocapture`.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use pbr_gl::reference::brdf;
use pbr_gl::scene::environment::{uv_to_direction, EnvImage, EnvSource, Environment};
use pbr_gl::scene::{MeshData, Transform};
use std::f64::consts::PI;

/// The paper's BRDF over a map, by multiple importance sampling.
struct Reference {
    map: EnvImage,
    /// Cumulative texel probabilities (the texel's largest component times its solid angle).
    cdf: Vec<f64>,
}

/// A texel's polar and azimuthal bounds: (cos θ at its top, at its bottom, φ0, φ1) in the
/// map's convention (u = 0.5 + φ / 2π measured by `uv_to_direction`).
fn texel_bounds(x: usize, y: usize, w: usize, h: usize) -> (f64, f64, f64, f64) {
    let (t0, t1) = (y as f64 / h as f64 * PI, (y + 1) as f64 / h as f64 * PI);
    let (p0, p1) = (
        (x as f64 / w as f64 - 0.5) * 2.0 * PI,
        ((x + 1) as f64 / w as f64 - 0.5) * 2.0 * PI,
    );
    (t0.cos(), t1.cos(), p0, p1)
}

fn rgb(t: [f32; 3]) -> DVec3 {
    DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64)
}

fn texel_omega(y: usize, w: usize, h: usize) -> f64 {
    let (c0, c1, p0, p1) = texel_bounds(0, y, w, h);
    (c0 - c1) * (p1 - p0)
}

/// A small deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

impl Reference {
    fn new(map: &EnvImage) -> Self {
        let (w, h) = (map.width as usize, map.height as usize);
        let mean =
            map.texels.iter().map(|t| t[0] + t[1] + t[2]).sum::<f32>() as f64 / (3 * w * h) as f64;
        let mut cdf = Vec::with_capacity(w * h);
        let mut total = 0.0;
        for y in 0..h {
            let omega = texel_omega(y, w, h);
            for x in 0..w {
                let t = map.texels[y * w + x];
                // Every texel that holds light has a chance: no bias.
                total += (t[0].max(t[1]).max(t[2]) as f64 + 1e-3 * mean) * omega;
                cdf.push(total);
            }
        }
        for c in &mut cdf {
            *c /= total;
        }
        Reference {
            map: map.clone(),
            cdf,
        }
    }

    fn texel_of(&self, d: DVec3) -> usize {
        let (w, h) = (self.map.width as usize, self.map.height as usize);
        let u = 0.5 + d.x.atan2(-d.z) / (2.0 * PI);
        let v = d.y.clamp(-1.0, 1.0).acos() / PI;
        let x = ((u * w as f64) as usize).min(w - 1);
        let y = ((v * h as f64) as usize).min(h - 1);
        y * w + x
    }

    fn radiance(&self, i: usize) -> DVec3 {
        rgb(self.map.texels[i])
    }

    /// The light strategy's density per solid angle towards `d`.
    fn pdf_light(&self, d: DVec3) -> f64 {
        let i = self.texel_of(d);
        let p = self.cdf[i] - if i == 0 { 0.0 } else { self.cdf[i - 1] };
        let w = self.map.width as usize;
        p / texel_omega(i / w, w, self.map.height as usize)
    }

    fn sample_light(&self, rng: &mut Rng) -> DVec3 {
        let u = rng.next();
        let i = self.cdf.partition_point(|&c| c < u).min(self.cdf.len() - 1);
        let (w, h) = (self.map.width as usize, self.map.height as usize);
        let (c0, c1, p0, p1) = texel_bounds(i % w, i / w, w, h);
        // Uniform in solid angle within the texel.
        let cos_t = c1 + (c0 - c1) * rng.next();
        let phi = p0 + (p1 - p0) * rng.next();
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        DVec3::new(sin_t * phi.sin(), cos_t, -sin_t * phi.cos())
    }

    /// ∫ f(n, v, l) L(l) n·l dl with `samples` of each strategy.
    #[allow(clippy::too_many_arguments)]
    fn integrate(
        &self,
        n: DVec3,
        v: DVec3,
        albedo: DVec3,
        metal: f64,
        r: f64,
        samples: u32,
        seed: u64,
    ) -> DVec3 {
        let rr = r.clamp(brdf::MIN_ROUGHNESS, 1.0);
        let alpha = rr * rr;
        let specular_share = if metal >= 1.0 { 1.0 } else { 0.5 };
        let (t, b) = pbr_gl::reference::environment::frame(n);
        let pdf_brdf = |l: DVec3| {
            let hh = (v + l).normalize();
            let (noh, voh) = (n.dot(hh).max(0.0), v.dot(hh).max(1e-9));
            specular_share * brdf::d_ggx(noh, rr) * noh / (4.0 * voh)
                + (1.0 - specular_share) * n.dot(l).max(0.0) / PI
        };
        let value = |l: DVec3| {
            let nol = n.dot(l);
            if nol <= 0.0 {
                return DVec3::ZERO;
            }
            let terms = brdf::terms(n, v, l, albedo, metal, r);
            let pdf = self.pdf_light(l) + pdf_brdf(l);
            (terms.diffuse + terms.specular) * self.radiance(self.texel_of(l)) * nol / pdf
        };
        let mut rng = Rng(seed);
        let mut sum = DVec3::ZERO;
        for _ in 0..samples {
            sum += value(self.sample_light(&mut rng));
            let (u1, u2) = (rng.next(), rng.next());
            let l = if rng.next() < specular_share {
                let phi = 2.0 * PI * u1;
                let cos_t = ((1.0 - u2) / (1.0 + (alpha * alpha - 1.0) * u2)).sqrt();
                let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                let hh = t * (sin_t * phi.cos()) + b * (sin_t * phi.sin()) + n * cos_t;
                2.0 * v.dot(hh) * hh - v
            } else {
                let (rad, phi) = (u1.sqrt(), 2.0 * PI * u2);
                let z = (1.0 - u1).max(0.0).sqrt();
                t * (rad * phi.cos()) + b * (rad * phi.sin()) + n * z
            };
            sum += value(l.normalize());
        }
        sum / samples as f64
    }
}

fn load(name: &str) -> Option<EnvImage> {
    let dir = shared_assets("environment under a real sky")?;
    let path = dir.join("polyhaven-hdri").join(name);
    let bytes = std::fs::read(&path).unwrap();
    Some(EnvImage::decode(&path, &bytes).unwrap())
}

/// The direction of the map's brightest texel.
fn sun_of(map: &EnvImage) -> DVec3 {
    let (i, _) = map
        .texels
        .iter()
        .enumerate()
        .max_by(|a, b| a.1[1].total_cmp(&b.1[1]))
        .unwrap();
    let (w, h) = (map.width as f64, map.height as f64);
    uv_to_direction(
        ((i % map.width as usize) as f64 + 0.5) / w,
        ((i / map.width as usize) as f64 + 0.5) / h,
    )
}

/// A sphere of `metal` and `roughness` under `map` alone, seen from 50° round from the sun
/// (its highlight, its lit side and its terminator all in view), the environment turned by
/// `rotation` and the camera with it (the sphere's 144 segments make it the same mesh turned
/// by any multiple of 2.5°, 240° included).
fn sky_scene(map: &EnvImage, metal: f32, roughness: f32, rotation: f32) -> pbr_gl::Scene {
    let mut s = empty_scene(128);
    s.camera.distance = 3.2;
    let sun = sun_of(map);
    s.camera.theta_deg = (sun.z.atan2(sun.x).to_degrees() + 50.0 - rotation as f64) as f32;
    s.camera.phi_deg = 10.0;
    s.objects.push(constant_object(
        "sphere",
        MeshData::uv_sphere(1.0, 144, 72),
        [0.95, 0.64, 0.54],
        metal,
        roughness,
        Transform::default(),
    ));
    let mut env = Environment::new(EnvSource::Map(map.clone()));
    env.rotation_deg = rotation;
    s.environment = Some(env);
    s.render.ambient = Vec3::ZERO;
    s
}

struct Errors {
    mean: f64,
    worst_ratio: f64,
    noise: f64,
}

/// The sphere's pixels (every `step`th, n·v ≥ 0.1) against the reference: the mean relative
/// error of the RGB sums, the largest ratio GPU / reference, and the reference's own noise
/// (the mean relative difference of two independent halves, halved).
fn against_reference(
    reference: &Reference,
    map: &EnvImage,
    metal: f32,
    roughness: f32,
    step: usize,
) -> Errors {
    let s = sky_scene(map, metal, roughness, 0.0);
    let px = sphere_pixels(&s, -1.0);
    let albedo = DVec3::new(0.95, 0.64, 0.54);
    let sum = |x: DVec3| x.x + x.y + x.z;
    let (mut err, mut worst, mut noise, mut count) = (0.0, 0f64, 0.0, 0usize);
    for (k, (n, v, got)) in px.iter().enumerate().step_by(step) {
        if n.dot(*v) < 0.1 {
            continue;
        }
        let args = (*n, *v, albedo, metal as f64, roughness as f64);
        let a = reference.integrate(args.0, args.1, args.2, args.3, args.4, 256, k as u64 * 2);
        let b = reference.integrate(
            args.0,
            args.1,
            args.2,
            args.3,
            args.4,
            256,
            k as u64 * 2 + 1,
        );
        let want = sum(a + b) / 2.0;
        err += (sum(*got) - want).abs() / want;
        worst = worst.max(sum(*got) / want);
        noise += (sum(a) - sum(b)).abs() / (2.0 * want);
        count += 1;
    }
    assert!(count > 200, "{count} pixels");
    Errors {
        mean: err / count as f64,
        worst_ratio: worst,
        noise: noise / count as f64,
    }
}

const SPHERES: [(f32, f32); 6] = [
    (0.0, 0.05),
    (0.0, 0.5),
    (0.0, 0.9),
    (1.0, 0.05),
    (1.0, 0.5),
    (1.0, 0.9),
];

/// Dielectric and metal spheres at roughness 0.05, 0.5 and 0.9 under both real skies: the
/// GPU's linear HDR within 5% mean of the reference per sphere, no pixel above 2x it — but
/// for two spheres under the garden, whose bounds are the measured errors with a margin:
/// - the mirror-like metal (measured 9.3%): it reflects the garden's gravel, texel-sized
///   detail, where below the first prefiltered level's α (1/32) the lookup mixes the sharp
///   map and that level linearly in α, while the true lobe's tails (a fifth of GGX's energy
///   lies past twice α) blur the gravel more than the mix does; under the pure sky, 0.6%.
/// - the metal at roughness 0.5 (5.3%): the split sum's own lobe-shape error on what is
///   left once the sun is lit apart (its n = v = r lobe is not the oblique lobe a sphere
///   shows at mid roughness; 3.9% under the pure sky).
#[test]
fn spheres_under_real_skies_match_a_brute_force_reference() {
    let mut failed = Vec::new();
    for name in ["chinese_garden_1k.hdr", "qwantani_afternoon_puresky_1k.hdr"] {
        let Some(map) = load(name) else { return };
        let reference = Reference::new(&map);
        for (metal, roughness) in SPHERES {
            let bound = match (name, metal, roughness) {
                ("chinese_garden_1k.hdr", 1.0, 0.05) => 0.11,
                ("chinese_garden_1k.hdr", 1.0, 0.5) => 0.065,
                _ => 0.05,
            };
            let e = against_reference(&reference, &map, metal, roughness, 23);
            eprintln!(
                "{name}: metalness {metal}, roughness {roughness}: mean relative error {:.4}, \
                 worst ratio {:.3}, reference noise {:.4}",
                e.mean, e.worst_ratio, e.noise
            );
            if e.mean > bound || e.worst_ratio > 2.0 {
                failed.push(format!(
                    "{name} metal {metal} r {roughness}: {:.4} / {:.3}",
                    e.mean, e.worst_ratio
                ));
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// Turning the map and the camera together by 240° gives the same picture, every term (the
/// diffuse light included), within 1% mean.
#[test]
fn rotating_the_sky_and_the_camera_together_changes_nothing() {
    let Some(map) = load("chinese_garden_1k.hdr") else {
        return;
    };
    for (metal, roughness) in [(0.0, 0.9), (1.0, 0.05), (1.0, 0.5)] {
        let mut r = renderer();
        let a = r
            .render(&sky_scene(&map, metal, roughness, 0.0), 0.0)
            .unwrap()
            .luminance;
        let b = r
            .render(&sky_scene(&map, metal, roughness, 240.0), 0.0)
            .unwrap()
            .luminance;
        let (mut diff, mut total) = (0.0, 0.0);
        for (p, q) in a.pixels().zip(b.pixels()) {
            for c in 0..3 {
                diff += (p[c] - q[c]).abs() as f64;
                total += p[c] as f64;
            }
        }
        eprintln!(
            "metalness {metal}, roughness {roughness}: rotated by 240° differs by {:.4} of the light",
            diff / total
        );
        assert!(diff / total < 0.01, "{metal} {roughness}: {}", diff / total);
    }
}

/// The sun past half floats' 65504 is neither infinity in the frame nor thrown away: the
/// background where the sun is holds its radiance; and the irradiance of the bluer sky is
/// non-negative everywhere and, against the exact convolution, within 2%.
#[test]
fn the_sun_survives_and_the_irradiance_is_exact_and_never_negative() {
    for name in ["chinese_garden_1k.hdr", "qwantani_afternoon_puresky_1k.hdr"] {
        let Some(map) = load(name) else { return };
        let env = Environment::new(EnvSource::Map(map.clone()));
        let mut s = sky_scene(&map, 0.0, 0.9, 0.0);
        // Look straight at the sun.
        let sun = sun_of(&map);
        s.camera.set_eye(-(sun * 3.0).as_vec3());
        s.objects.clear();
        let mut r = renderer();
        let frame = r.render(&s, 0.0).unwrap();
        assert_finite(name, &frame.luminance);
        let brightest = frame.luminance.pixels().map(|p| p[1]).fold(0f32, f32::max) as f64;
        let texel = map.texels.iter().map(|t| t[1]).fold(0f32, f32::max) as f64;
        eprintln!(
            "{name}: the sun's texel {texel:.0}, the brightest background pixel {brightest:.0}"
        );
        assert!(brightest > 0.3 * texel, "{brightest} vs {texel}");
        // The irradiance against the exact sum over every texel of the full map.
        let maps = env.inputs();
        let (w, h) = (map.width as usize, map.height as usize);
        let sun = maps.sun.expect("a sun");
        let lum = |c: DVec3| 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
        let total: f64 = (0..w * h)
            .map(|i| lum(rgb(map.texels[i])) * texel_omega(i / w, w, h))
            .sum();
        eprintln!(
            "{name}: its sun holds {:.0}% of the map's power, a disc of radius {:.2}°",
            100.0 * lum(sun.irradiance) / total,
            sun.radius.to_degrees()
        );
        let (mut worst, mut negative) = (0f64, 0usize);
        for k in 0..64 {
            let n = uv_to_direction(
                ((k * 37) % 64) as f64 / 64.0 + 0.01,
                (k as f64 + 0.5) / 64.0,
            );
            let mut exact = DVec3::ZERO;
            for y in 0..h {
                let omega = texel_omega(y, w, h);
                for x in 0..w {
                    let l =
                        uv_to_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
                    exact += rgb(map.texels[y * w + x]) * omega * n.dot(l).max(0.0);
                }
            }
            let got = maps.irradiance.sample(n) + sun.irradiance * n.dot(sun.direction).max(0.0);
            if got.min_element() < 0.0 {
                negative += 1;
            }
            worst = worst.max((got - exact).abs().max_element() / exact.max_element());
        }
        eprintln!("{name}: irradiance map against the exact convolution: worst {worst:.4}");
        assert_eq!(negative, 0);
        assert!(worst < 0.02, "{name}: {worst}");
    }
}

/// The precomputation's time for the garden at 1k and resampled to 4k (the CPU's inputs, the
/// upload, the GPU's prefilter and table: what a scene's upload adds), median of 3, and the
/// GPU memory it holds; run on demand:
/// `cargo test --release --test environment_sky -- --ignored --nocapture`.
#[test]
#[ignore]
fn the_precomputation_timed_at_1k_and_4k() {
    let Some(map) = load("chinese_garden_1k.hdr") else {
        return;
    };
    let big = EnvImage::from_fn("garden-4k", 4096, |d| map.sample(d));
    for m in [map, big] {
        let mut s = sky_scene(&m, 1.0, 0.5, 0.0);
        s.objects.clear();
        let mut r = renderer();
        let mut times = Vec::new();
        for _ in 0..3 {
            let t = std::time::Instant::now();
            let gpu = r.renderer().upload(&s).unwrap();
            drop(gpu);
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let w = m.width as u64;
        // The map's chain as RGB16F (4/3 of level 0), the prefiltered chain as RGBA16F from
        // its first level, the irradiance, the table.
        let first = pbr_gl::scene::environment::first_level_width(m.width) as u64;
        let bytes =
            w * w / 2 * 6 * 4 / 3 + first * first / 2 * 8 * 4 / 3 + 64 * 32 * 6 + 32 * 32 * 8;
        eprintln!(
            "{} ({}x{}): ready in {:.0} ms (median of 3: {:.0?}); GPU memory {:.1} MiB",
            m.name.display(),
            m.width,
            m.height,
            times[1],
            times,
            bytes as f64 / (1 << 20) as f64
        );
    }
}

/// docs/frame.md's and tutorial chapter 9's picture: the six spheres under each real sky, the
/// GPU's frame above and the reference (every covered pixel, 2 x 256 samples of each
/// strategy) below, both through the same tone map (PBR Neutral, exposure 1, gamma 2.2) on the
/// CPU. Run on demand, writing into `PBR_GL_FIGURE_DIR` (docs/images):
/// `PBR_GL_FIGURE_DIR=docs/images cargo test --release --test environment_sky -- --ignored`.
#[test]
#[ignore]
fn figure_spheres_under_real_skies_against_the_reference() {
    let Some(dir) = std::env::var_os("PBR_GL_FIGURE_DIR") else {
        eprintln!("set PBR_GL_FIGURE_DIR to the folder the figure goes in");
        return;
    };
    let tone = |l: DVec3| {
        let b = pbr_gl::reference::tonemap::bytes(
            pbr_gl::scene::ToneMapper::PbrNeutral,
            l,
            1.0,
            1.0,
            2.2,
        );
        image::Rgb(b)
    };
    for (name, file) in [
        ("chinese_garden_1k.hdr", "env-garden-vs-reference.png"),
        (
            "qwantani_afternoon_puresky_1k.hdr",
            "env-puresky-vs-reference.png",
        ),
    ] {
        let Some(map) = load(name) else { return };
        let reference = Reference::new(&map);
        let size = 96u32;
        let mut out = image::RgbImage::new(size * 6, size * 2);
        for (k, (metal, roughness)) in SPHERES.iter().enumerate() {
            let mut s = sky_scene(&map, *metal, *roughness, 0.0);
            s.render.width = size;
            s.render.height = size;
            let mut r = renderer();
            let frame = r.render(&s, 0.0).unwrap();
            let (a, b) = r.renderer().read_gbuffer();
            let eye = s.camera.eye().as_dvec3();
            for (x, y, pa) in a.enumerate_pixels() {
                let l = frame.luminance.get_pixel(x, y);
                let got = DVec3::new(l[0] as f64, l[1] as f64, l[2] as f64);
                let pb = b.get_pixel(x, y);
                let normal = DVec3::new(pa[3] as f64, pb[0] as f64, pb[1] as f64);
                let want = if normal.length() < 0.5 {
                    got // the background: the same map, no integral to take
                } else {
                    let p = DVec3::new(pa[0] as f64, pa[1] as f64, pa[2] as f64);
                    let albedo = DVec3::new(0.95, 0.64, 0.54);
                    let (n, v) = (normal.normalize(), (eye - p).normalize());
                    let seed = (y * size + x) as u64;
                    reference.integrate(n, v, albedo, *metal as f64, *roughness as f64, 512, seed)
                };
                out.put_pixel(k as u32 * size + x, y, tone(got));
                out.put_pixel(k as u32 * size + x, size + y, tone(want));
            }
        }
        let path = std::path::Path::new(&dir).join(file);
        out.save(&path).unwrap();
        eprintln!("wrote {}", path.display());
    }
}
