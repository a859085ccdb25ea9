//! Values with their own rules, each checked while it is deserialized, so that toml reports the
//! exact position of a bad value.

use super::super::{hex_color, MAX_SIZE};
use crate::error::Result;
use glam::Vec3;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;

/// A linear colour: `[r, g, b]` floats or a hex string `"rrggbb"` read as bytes/255.
pub(super) struct Color(pub(super) Vec3);

impl<'de> Deserialize<'de> for Color {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Color;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a colour: [r, g, b] linear floats, or a hex string like \"e0bd91\"")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Color, E> {
                hex_color(s).map(Color).ok_or_else(|| {
                    E::custom(format!(
                        "{s:?} is not a hex colour: write six hex digits like \"e0bd91\", or [r, g, b]"
                    ))
                })
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Color, A::Error> {
                let c = rgb_from_seq(seq)?;
                if c.iter().any(|v| *v < 0.0 || !v.is_finite()) {
                    return Err(de::Error::custom(
                        "colour components must be finite and ≥ 0",
                    ));
                }
                Ok(Color(Vec3::from_array(c)))
            }
        }
        d.deserialize_any(V)
    }
}

pub(super) fn rgb_from_seq<'de, A: SeqAccess<'de>>(mut seq: A) -> Result<[f32; 3], A::Error> {
    let mut c = [0.0f32; 3];
    for (i, slot) in c.iter_mut().enumerate() {
        *slot = seq
            .next_element::<f64>()?
            .ok_or_else(|| de::Error::invalid_length(i, &"three numbers [r, g, b]"))?
            as f32;
    }
    if seq.next_element::<f64>()?.is_some() {
        return Err(de::Error::invalid_length(4, &"three numbers [r, g, b]"));
    }
    Ok(c)
}

/// A map in the scene file: a path (string), a number, or `[r, g, b]`.
pub(super) enum MapValue {
    Path(String),
    Number(f32),
    Rgb([f32; 3]),
}

impl<'de> Deserialize<'de> for MapValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = MapValue;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a path to a PNG file, a number, or [r, g, b]")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<MapValue, E> {
                Ok(MapValue::Path(s.to_string()))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<MapValue, E> {
                Ok(MapValue::Number(v as f32))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<MapValue, E> {
                Ok(MapValue::Number(v as f32))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<MapValue, A::Error> {
                rgb_from_seq(seq).map(MapValue::Rgb)
            }
        }
        d.deserialize_any(V)
    }
}

/// A value checked by its rule `R` while it is deserialized: the scene file's numbers that
/// must lie in a range, one type for all of them (the rules below).
pub(super) struct Checked<R: Rule>(pub(super) R::Out);

/// What a [`Checked`] value is read as, and what it must be.
pub(super) trait Rule {
    /// As serde reads it.
    type Raw: for<'de> Deserialize<'de>;
    /// As the scene uses it.
    type Out;
    /// The value, or what is wrong with it.
    fn check(raw: Self::Raw) -> Result<Self::Out, String>;
}

impl<'de, R: Rule> Deserialize<'de> for Checked<R> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        R::check(R::Raw::deserialize(d)?)
            .map(Checked)
            .map_err(de::Error::custom)
    }
}

/// Declares rules: a marker type, what it reads and gives, and its check.
macro_rules! rules {
    ($($(#[$doc:meta])* $alias:ident = $rule:ident($raw:ty => $out:ty) |$v:ident| $check:expr;)*) => {$(
        $(#[$doc])*
        pub(super) enum $rule {}
        impl Rule for $rule {
            type Raw = $raw;
            type Out = $out;
            fn check($v: $raw) -> Result<$out, String> {
                $check
            }
        }
        $(#[$doc])*
        pub(super) type $alias = Checked<$rule>;
    )*};
}

rules! {
    /// A finite number (TOML has `nan` and `inf`).
    Finite = IsFinite(f64 => f32) |v| if v.is_finite() && v.abs() <= f32::MAX as f64 {
        Ok(v as f32)
    } else {
        Err(format!("must be a finite number, not {v}"))
    };
    /// A finite number ≥ 0.
    NonNegative = IsNonNegative(f64 => f32) |v| match IsFinite::check(v)? {
        v if v >= 0.0 => Ok(v),
        v => Err(format!("must be ≥ 0, not {v}")),
    };
    /// A number > 0.
    Positive = IsPositive(f64 => f32) |v| if v > 0.0 && v.is_finite() {
        Ok(v as f32)
    } else {
        Err(format!("must be a number > 0, not {v}"))
    };
    /// A size in pixels, 1..=[`MAX_SIZE`].
    Size = IsSize(i64 => u32) |v| if (1..=MAX_SIZE as i64).contains(&v) {
        Ok(v as u32)
    } else {
        Err(format!("must be a whole number of pixels in 1..={MAX_SIZE}, not {v}"))
    };
    /// The number of lights of the orbiting rig, 0..=[`MAX_LIGHTS`](crate::scene::MAX_LIGHTS).
    LightCount = IsLightCount(i64 => u32) |v| {
        let max = crate::scene::MAX_LIGHTS as i64;
        if (0..=max).contains(&v) {
            Ok(v as u32)
        } else {
            Err(format!("must be a whole number of lights in 0..={max}, not {v}"))
        }
    };
    /// `[x, y, z]`, finite.
    Point = IsPoint([f64; 3] => [f32; 3]) |v| if v.iter().all(|c| c.is_finite() && c.abs() <= 1e30) {
        Ok(v.map(|c| c as f32))
    } else {
        Err(format!(
            "[{}, {}, {}]: every component must be a finite number",
            v[0], v[1], v[2]
        ))
    };
}

impl Point {
    /// As a vector.
    pub(super) fn vec3(&self) -> Vec3 {
        Vec3::from_array(self.0)
    }
}

/// `scale`: one number, or `[x, y, z]`.
pub(super) struct ScaleValue(pub(super) Vec3);

impl<'de> Deserialize<'de> for ScaleValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ScaleValue;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or [x, y, z]")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScaleValue, E> {
                checked_scale(Vec3::splat(v as f32)).map_err(E::custom)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScaleValue, E> {
                self.visit_f64(v as f64)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<ScaleValue, A::Error> {
                checked_scale(Vec3::from_array(rgb_from_seq(seq)?)).map_err(de::Error::custom)
            }
        }
        d.deserialize_any(V)
    }
}

/// A scale must be finite and non-zero on every axis (a zero collapses the object; a negative
/// one mirrors it, which is allowed).
pub(super) fn checked_scale(v: Vec3) -> Result<ScaleValue, String> {
    if v.is_finite() && v.abs().min_element() > 1e-12 && v.abs().max_element() < 1e30 {
        Ok(ScaleValue(v))
    } else {
        Err(format!(
            "scale {v}: give finite, non-zero numbers (negative mirrors the object)"
        ))
    }
}
