//! The lights compiled in: once a fused or forward frame's lights repeat from one frame to the
//! next, its program is compiled again with them written in as constants
//! (`LIGHTS_COMPILED_IN`, lighting.frag), in place of the loop over the uniform block.
//!
//! Why: llvmpipe (Mesa 22.3) reads a uniform in a fragment shader lane by lane, one load and
//! one insert per pixel for each component, so a light's 36 floats cost more at every pixel
//! than its shading; constants cost nothing, and fold (a light's kind, its shadow's mode)
//! before the shader runs (docs/performance.md, "The lights compiled in"). The program is the
//! same code, the loop's body written out once per light, so a frame drawn either way has the
//! same image (`tests/compiled_in.rs`).

use super::{GpuLight, ProgramKey, Programs};
use crate::error::Result;
use std::rc::Rc;

/// `key`'s program, with the lights compiled in where `define` is given — or, should that
/// program fail to compile (a driver's limit on a line's or a shader's length), the loop's,
/// with a warning, and `failed` set so that the pass stops trying.
pub(super) fn program(
    programs: &Programs,
    key: ProgramKey,
    define: &Option<Rc<str>>,
    failed: &std::cell::Cell<bool>,
) -> Result<Rc<crate::gl::Program>> {
    match define.as_deref().filter(|_| !failed.get()) {
        Some(define) => programs.get_with(key, define).or_else(|e| {
            log::warn!("the lights compiled in did not compile ({e}); drawing with the loop");
            failed.set(true);
            programs.get(key)
        }),
        None => programs.get(key),
    }
}

/// The `#define` line (`LIGHTS_COMPILED_IN` and its value) that sums lighting.frag's
/// `light_term` over `lights`, each written as a `Light` constant, or `None` for no lights
/// (nothing to gain) or a value a GLSL literal cannot hold (not finite).
pub(super) fn define(lights: &[GpuLight]) -> Option<String> {
    let floats: &[f32] = bytemuck::cast_slice(lights);
    if lights.is_empty() || !floats.iter().all(|v| v.is_finite()) {
        return None;
    }
    let terms: Vec<String> = lights
        .iter()
        .map(|l| format!("light_term({}, s, m, V, rot)", light(l)))
        .collect();
    Some(format!("LIGHTS_COMPILED_IN ({})", terms.join(" + ")))
}

/// `l` as a constructor of lights.glsl's `struct Light`, field by field (the matrix by columns,
/// as std140 holds it).
fn light(l: &GpuLight) -> String {
    let vec4 = |v: &[f32; 4]| format!("vec4({})", literals(v));
    format!(
        "Light({}, {}, {}, {}, {}, mat4({}))",
        vec4(&l.position_kind),
        vec4(&l.direction_cos),
        vec4(&l.color_cos),
        vec4(&l.shadow),
        vec4(&l.cube),
        literals(&l.shadow_vp)
    )
}

/// GLSL float literals that read back as the same `f32`s: Rust's shortest round-trip form
/// (`1.0`, `0.1`, `1e-5`, `-0.0`), each a valid GLSL floating constant.
fn literals(values: &[f32]) -> String {
    let each: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    each.join(", ")
}

/// The last lights drawn, to see them repeat.
#[derive(Default)]
pub(super) struct Repeats {
    last: Vec<GpuLight>,
    define: Option<Rc<str>>,
}

impl Repeats {
    /// The define to compile `lights` in with, if they are the lights of the call before
    /// (made once for them); else `None`, and they are remembered.
    pub(super) fn check(&mut self, lights: &[GpuLight]) -> Option<Rc<str>> {
        if self.last != lights {
            self.last = lights.to_vec();
            self.define = None;
            return None;
        }
        if self.define.is_none() {
            self.define = define(lights).map(Rc::from);
        }
        self.define.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn a_light(x: f32) -> GpuLight {
        GpuLight {
            position_kind: [x, 1e-5, -0.0, 1.0],
            direction_cos: [0.1, -0.7, 1e20, 0.9],
            color_cos: [220.0, 3.4028235e38, f32::MIN_POSITIVE, 0.95],
            shadow_vp: std::array::from_fn(|i| (i as f32 + 0.5) / 7.0),
            ..Default::default()
        }
    }

    #[test]
    fn every_value_is_written_as_a_literal_that_reads_back_the_same() {
        let l = a_light(1.0 / 3.0);
        let text = light(&l);
        let bare = ["Light(", "vec4(", "mat4(", ")"]
            .iter()
            .fold(text.clone(), |t, cut| t.replace(cut, ""));
        let numbers: Vec<f32> = bare.split(", ").map(|t| t.parse().unwrap()).collect();
        let want: &[f32] = bytemuck::cast_slice(std::slice::from_ref(&l));
        assert_eq!(numbers.len(), 36, "{text}");
        for (got, want) in numbers.iter().zip(want) {
            assert_eq!(got.to_bits(), want.to_bits(), "{text}");
        }
        // Every literal has a point or an exponent: GLSL reads "1" as an int.
        assert!(!text.contains("(1,") && !text.contains(" 0,"), "{text}");
    }

    #[test]
    fn the_define_sums_one_term_a_light_and_refuses_what_glsl_cannot_write() {
        let two = [a_light(1.0), a_light(2.0)];
        let d = define(&two).unwrap();
        assert!(d.starts_with("LIGHTS_COMPILED_IN (light_term(Light(vec4(1.0, "));
        assert_eq!(d.matches("light_term(").count(), 2);
        assert_eq!(d.matches(" + ").count(), 1);
        assert!(!d.contains('\n'));
        assert_eq!(define(&[]), None);
        let mut bad = a_light(1.0);
        bad.cube[3] = f32::NAN;
        assert_eq!(define(&[bad]), None);
        bad.cube[3] = f32::INFINITY;
        assert_eq!(define(&[a_light(1.0), bad]), None);
    }

    #[test]
    fn lights_are_compiled_in_from_their_second_call_until_they_change() {
        let mut r = Repeats::default();
        let (a, b) = ([a_light(1.0)], [a_light(2.0)]);
        assert!(r.check(&a).is_none());
        let first = r.check(&a).expect("repeated");
        assert!(Rc::ptr_eq(&first, &r.check(&a).unwrap()), "made once");
        assert!(r.check(&b).is_none());
        assert!(r.check(&a).is_none(), "changed back: a first call again");
        assert_eq!(*r.check(&a).unwrap(), *first);
        assert!(r.check(&[]).is_none());
        assert!(r.check(&[]).is_none(), "no lights: nothing to compile in");
    }
}
