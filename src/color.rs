//! Colour encodings: the sRGB transfer curves, exact (IEC 61966-2-1), used to decode albedo
//! maps on the CPU and by the tests' expectations.

/// The exact sRGB decoding curve (IEC 61966-2-1), byte value / 255 → linear.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The exact sRGB encoding curve, linear → encoded, both in 0..=1.
pub fn linear_to_srgb(c: f64) -> f64 {
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_curves_invert_each_other() {
        for i in 0..=255 {
            let c = i as f64 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-12);
        }
        assert_eq!(srgb_to_linear(1.0), 1.0);
    }
}
