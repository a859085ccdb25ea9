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
}

fn srgb_tables() -> &'static SrgbTables {
    static TABLES: std::sync::OnceLock<SrgbTables> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| SrgbTables {
        decode: std::array::from_fn(|b| crate::color::srgb_to_linear(b as f64 / 255.0) as f32),
        thresholds: std::array::from_fn(|b| {
            crate::color::srgb_to_linear((b as f64 + 0.5) / 255.0) as f32
        }),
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
    let tables = srgb_channels.map(|n| (srgb_tables(), n));
    let row = |y: &usize| {
        let y = *y;
        let mut row = vec![0u8; nw as usize * comps];
        let (r0, r1) = ((2 * y).min(h - 1) * w, (2 * y + 1).min(h - 1) * w);
        for x in 0..nw as usize {
            let (x0, x1) = ((2 * x).min(w - 1), (2 * x + 1).min(w - 1));
            for c in 0..comps {
                let texels = [r0 + x0, r0 + x1, r1 + x0, r1 + x1].map(|i| data[i * comps + c]);
                row[x * comps + c] = match tables {
                    Some((t, n)) if c < n => {
                        let mean = texels.iter().map(|&b| t.decode[b as usize]).sum::<f32>() / 4.0;
                        t.thresholds.partition_point(|&edge| edge < mean) as u8
                    }
                    _ => ((texels.iter().map(|&b| b as u32).sum::<u32>() + 2) / 4) as u8,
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
