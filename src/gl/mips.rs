//! Mip chains made on the CPU: each level the box filter (the mean of the 2 x 2 texels it
//! covers) of the one before, in linear light for sRGB colour — the chain every map is
//! uploaded with, the same on every driver (docs/performance.md, "Start-up's upload").

/// Channels per texel of a pixel transfer format.
pub(super) fn components(format: u32) -> usize {
    match format {
        glow::RED => 1,
        glow::RG => 2,
        glow::RGB => 3,
        _ => 4,
    }
}

/// The next mip level of tightly packed `data` (`width` x `height` texels of `format` and
/// `ty`: FLOAT, UNSIGNED_BYTE or UNSIGNED_SHORT): each texel the mean of the 2 x 2 it covers
/// (edge texels repeated for odd sizes). Returns it and its size.
pub fn half_level(
    data: &[u8],
    width: u32,
    height: u32,
    format: u32,
    ty: u32,
) -> (Vec<u8>, u32, u32) {
    let comps = components(format);
    let (nw, nh) = ((width / 2).max(1), (height / 2).max(1));
    let (w, h) = (width as usize, height as usize);
    let at = |x: usize, y: usize, c: usize| (y.min(h - 1) * w + x.min(w - 1)) * comps + c;
    let mean = |get: &dyn Fn(usize) -> f64, x: usize, y: usize, c: usize| {
        let (x0, y0) = (2 * x, 2 * y);
        (get(at(x0, y0, c))
            + get(at(x0 + 1, y0, c))
            + get(at(x0, y0 + 1, c))
            + get(at(x0 + 1, y0 + 1, c)))
            / 4.0
    };
    let n = nw as usize * nh as usize * comps;
    let mut out = Vec::with_capacity(n * 4);
    let texels = (0..nh as usize)
        .flat_map(|y| (0..nw as usize).flat_map(move |x| (0..comps).map(move |c| (x, y, c))));
    match ty {
        glow::FLOAT => {
            let v: Vec<f32> = bytemuck::pod_collect_to_vec(data);
            let get = |i: usize| v[i] as f64;
            for (x, y, c) in texels {
                out.extend_from_slice(&(mean(&get, x, y, c) as f32).to_ne_bytes());
            }
        }
        glow::UNSIGNED_SHORT => {
            let v: Vec<u16> = bytemuck::pod_collect_to_vec(data);
            let get = |i: usize| v[i] as f64;
            for (x, y, c) in texels {
                out.extend_from_slice(&(mean(&get, x, y, c).round() as u16).to_ne_bytes());
            }
        }
        _ => return half_level_u8(data, width, height, comps, None),
    }
    (out, nw, nh)
}

/// Bytes → linear values, and the linear values halfway between consecutive bytes, of the
/// exact sRGB curve: an sRGB byte's mip level is averaged in linear light and encoded back to
/// the nearest byte.
struct SrgbTables {
    decode: [f32; 256],
    thresholds: [f32; 255],
    /// For a linear value v in 0..=1, a byte near its encoding, at `(v · ENCODE_STEPS) as
    /// usize` — [`SrgbTables::encode`] then steps to the exact one (one step or none).
    near: Vec<u8>,
}

/// The resolution of [`SrgbTables::near`].
const ENCODE_STEPS: usize = 1 << 16;

impl SrgbTables {
    /// The nearest byte to linear `v`: how many of the halfway values lie below it.
    fn encode(&self, v: f32) -> u8 {
        let t = &self.thresholds;
        let mut b = self.near
            [((v.clamp(0.0, 1.0) * ENCODE_STEPS as f32) as usize).min(ENCODE_STEPS)]
            as usize;
        while b < 255 && t[b] < v {
            b += 1;
        }
        while b > 0 && t[b - 1] >= v {
            b -= 1;
        }
        b as u8
    }
}

fn srgb_tables() -> &'static SrgbTables {
    static TABLES: std::sync::OnceLock<SrgbTables> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let thresholds: [f32; 255] =
            std::array::from_fn(|b| crate::color::srgb_to_linear((b as f64 + 0.5) / 255.0) as f32);
        let near = (0..=ENCODE_STEPS)
            .map(|i| {
                let v = i as f32 / ENCODE_STEPS as f32;
                thresholds.partition_point(|&edge| edge < v) as u8
            })
            .collect();
        SrgbTables {
            decode: std::array::from_fn(|b| crate::color::srgb_to_linear(b as f64 / 255.0) as f32),
            thresholds,
            near,
        }
    })
}

/// [`half_level`] of 8-bit texels, `comps` per texel: the mean of each 2 x 2 rounded to the
/// nearest byte, in linear light for the colour channels of an sRGB image (`srgb_channels`:
/// how many of the first channels are sRGB-encoded; alpha never is).
pub fn half_level_u8(
    data: &[u8],
    width: u32,
    height: u32,
    comps: usize,
    srgb_channels: Option<usize>,
) -> (Vec<u8>, u32, u32) {
    let (nw, nh) = ((width / 2).max(1), (height / 2).max(1));
    let (w, h) = (width as usize, height as usize);
    let (tables, srgb) = match srgb_channels {
        Some(n) => (Some(srgb_tables()), n),
        None => (None, 0),
    };
    let stride = w * comps;
    let row = |y: &usize| {
        let y = *y;
        let mut row = vec![0u8; nw as usize * comps];
        let r0 = &data[(2 * y).min(h - 1) * stride..][..stride];
        let r1 = &data[(2 * y + 1).min(h - 1) * stride..][..stride];
        for (x, out) in row.chunks_exact_mut(comps).enumerate() {
            let (x0, x1) = ((2 * x).min(w - 1) * comps, (2 * x + 1).min(w - 1) * comps);
            for (c, out) in out.iter_mut().enumerate() {
                let [a, b, p, q] = [r0[x0 + c], r0[x1 + c], r1[x0 + c], r1[x1 + c]];
                *out = match tables {
                    Some(t) if c < srgb => {
                        let d = |v: u8| t.decode[v as usize];
                        t.encode((d(a) + d(b) + d(p) + d(q)) / 4.0)
                    }
                    _ => ((a as u32 + b as u32 + p as u32 + q as u32 + 2) / 4) as u8,
                };
            }
        }
        row
    };
    let rows: Vec<usize> = (0..nh as usize).collect();
    // Large levels on every core; the small ones are not worth a thread.
    let out: Vec<u8> = if nw as usize * nh as usize >= 1 << 16 {
        crate::input::parallel_map(&rows, row).concat()
    } else {
        rows.iter().flat_map(row).collect()
    };
    (out, nw, nh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_srgb_encoding_is_the_nearest_byte() {
        // Against the definition (how many halfway values lie below), at every byte's value,
        // at each halfway value and its float neighbours, and at means of four bytes.
        let t = srgb_tables();
        let exact = |v: f32| t.thresholds.partition_point(|&edge| edge < v) as u8;
        let mut values: Vec<f32> = t.decode.to_vec();
        for &edge in &t.thresholds {
            values.extend([
                edge,
                f32::from_bits(edge.to_bits() - 1),
                f32::from_bits(edge.to_bits() + 1),
            ]);
        }
        let mut x = 12345u32;
        for _ in 0..100_000 {
            let mut byte = || {
                x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                t.decode[(x >> 24) as usize]
            };
            values.push((byte() + byte() + byte() + byte()) / 4.0);
        }
        values.extend([0.0, 1.0, -0.5, 2.0]);
        for v in values {
            assert_eq!(t.encode(v), exact(v), "{v}");
        }
    }

    #[test]
    fn a_mip_level_is_the_mean_of_the_texels_it_covers() {
        // 4 x 2 RGB bytes: the two 2 x 2 blocks' means.
        let data: Vec<u8> = (0..24).map(|i| (i * 10) as u8).collect();
        let (next, w, h) = half_level(&data, 4, 2, glow::RGB, glow::UNSIGNED_BYTE);
        assert_eq!((w, h), (2, 1));
        // Texel (0,0) averages texels 0, 1, 4, 5: channel 0 = (0 + 30 + 120 + 150) / 4.
        assert_eq!(next[0], 75);
        assert_eq!(next[3], 135); // texels 2, 3, 6, 7: (60 + 90 + 180 + 210) / 4
        let f: Vec<f32> = vec![1.0, 2.0, 3.0, 5.0, 7.0, 11.0]; // 3 x 2 RED
        let (next, w, h) = half_level(bytemuck::cast_slice(&f), 3, 2, glow::RED, glow::FLOAT);
        assert_eq!((w, h), (1, 1));
        let v: Vec<f32> = bytemuck::pod_collect_to_vec(&next);
        assert_eq!(v, vec![(1.0 + 2.0 + 5.0 + 7.0) / 4.0]);
        let (_, w, h) = half_level(&[9u8], 1, 1, glow::RED, glow::UNSIGNED_BYTE);
        assert_eq!((w, h), (1, 1));
    }
}
