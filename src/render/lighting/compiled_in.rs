//! The frame compiled in: once a fused or forward draw's lights and constants (the tone map's,
//! the ambient colour, the environment's) are those of the draw before, its program is
//! compiled again with them written in as constants — `LIGHTS_COMPILED_IN` (lighting.frag)
//! in place of the loop over the uniform block, `CONSTANTS_COMPILED_IN` in place of the
//! uniforms (tonemap.glsl, environment.glsl).
//!
//! Why: llvmpipe (Mesa 22.3) reads a uniform in a fragment shader lane by lane, one load and
//! one insert per pixel for each component, so a light's 36 floats cost more at every pixel
//! than its shading; constants cost nothing, and fold (a light's kind, its shadow's mode, the
//! environment's switches) before the shader runs (docs/performance.md, "The lights compiled
//! in"). The program is the same code, the loop's body written out once per light, so a frame
//! drawn either way has the same image (`tests/compiled_in.rs`).

use super::{Ambient, GpuLight, ProgramKey, Programs};
use crate::error::Result;
use crate::gl::Uniform;
use crate::scene::RenderSettings;
use std::cell::{Cell, RefCell};
use std::rc::Rc;

/// What the lighting pass keeps to compile its frames in.
pub(crate) struct CompiledIn {
    /// Whether to (on by default: `Renderer::set_lights_compiled_in`).
    pub(crate) on: bool,
    repeats: RefCell<Repeats>,
    /// Whether the last fused or forward draw was compiled in.
    pub(crate) was: Cell<bool>,
    /// Set when a program compiled in failed to compile: the uniforms from then on.
    failed: Cell<bool>,
}

impl CompiledIn {
    pub(super) fn new() -> Self {
        CompiledIn {
            on: true,
            repeats: Default::default(),
            was: Default::default(),
            failed: Default::default(),
        }
    }

    /// The defines that compile a fused or forward draw of `lights` into its program, if its
    /// lights and constants are the last such draw's (and compiling in is on and has not
    /// failed).
    pub(super) fn check(
        &self,
        lights: &[GpuLight],
        render: &RenderSettings,
        inv_gamma: f32,
        ambient: &Ambient,
    ) -> Option<Rc<str>> {
        let constants = constants(render, inv_gamma, ambient);
        let repeated = self.repeats.borrow_mut().check(lights, constants);
        let defines = repeated.filter(|_| self.on && !self.failed.get());
        self.was.set(defines.is_some());
        defines
    }

    /// `key`'s program, compiled in where `defines` are given — or, should that program fail
    /// to compile (a driver's limit on a line's or a shader's length), the general one, with a
    /// warning, and compiling in stops.
    pub(super) fn program(
        &self,
        programs: &Programs,
        key: ProgramKey,
        defines: &Option<Rc<str>>,
    ) -> Result<Rc<crate::gl::Program>> {
        match defines.as_deref() {
            Some(d) => programs.get_with(key, d).or_else(|e| {
                log::warn!("the frame compiled in did not compile ({e}); drawing with uniforms");
                self.failed.set(true);
                programs.get(key)
            }),
            None => programs.get(key),
        }
    }
}

/// Uniforms by name, with their values.
type Constants = Vec<(&'static str, Uniform)>;

/// The uniforms of a fused or forward draw that are the same at every pixel of a frame, and
/// from one frame to the next unless a setting changes: the tone map's, the ambient colour,
/// the environment's (the eye is not among them: it moves).
fn constants(render: &RenderSettings, inv_gamma: f32, ambient: &Ambient) -> Constants {
    let mut c = vec![
        ("u_exposure", Uniform::F32(render.exposure)),
        ("u_white", Uniform::F32(render.white_point)),
        ("u_inv_gamma", Uniform::F32(inv_gamma)),
        ("u_ambient", Uniform::Vec3(ambient.flat)),
    ];
    if let Some(env) = ambient.environment {
        c.extend(crate::render::shared::environment_values(env));
    }
    c
}

/// The `#define` lines (`NAME VALUE`, one a line) that compile a fused or forward draw's frame
/// into its program: `LIGHTS_COMPILED_IN`, lighting.frag's `light_term` summed over
/// `lights`, each written as a `Light` constant; and `CONSTANTS_COMPILED_IN` with the value of
/// each of `constants` (a uniform's name and value) as `C_` and its name in capitals, without
/// the `u_`. `None` where a value is not finite (no GLSL literal holds it).
pub(super) fn defines(lights: &[GpuLight], constants: &[(&str, Uniform)]) -> Option<String> {
    let floats: &[f32] = bytemuck::cast_slice(lights);
    let finite = |u: &Uniform| match *u {
        Uniform::F32(v) => v.is_finite(),
        Uniform::Vec2(v) => v.is_finite(),
        Uniform::Vec3(v) => v.is_finite(),
        Uniform::Bool(_) => true,
    };
    if !floats.iter().all(|v| v.is_finite()) || !constants.iter().all(|(_, u)| finite(u)) {
        return None;
    }
    let terms: Vec<String> = lights
        .iter()
        .map(|l| format!("light_term({}, s, m, V, rot)", light(l)))
        .collect();
    let sum = match terms.is_empty() {
        true => "vec3(0.0)".to_string(),
        false => format!("({})", terms.join(" + ")),
    };
    let mut lines = vec![format!("LIGHTS_COMPILED_IN {sum}")];
    lines.push("CONSTANTS_COMPILED_IN 1".into());
    for (name, value) in constants {
        let name = name.trim_start_matches("u_").to_uppercase();
        lines.push(format!("C_{name} {}", glsl(value)));
    }
    Some(lines.join("\n"))
}

/// `u` as a GLSL constant expression.
fn glsl(u: &Uniform) -> String {
    match *u {
        Uniform::F32(v) => literals(&[v]),
        Uniform::Vec2(v) => format!("vec2({})", literals(&v.to_array())),
        Uniform::Vec3(v) => format!("vec3({})", literals(&v.to_array())),
        Uniform::Bool(v) => v.to_string(),
    }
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

/// The last draw's lights and constants, to see them repeat, and their defines once they have.
#[derive(Default)]
pub(super) struct Repeats {
    last: Option<(Vec<GpuLight>, Constants)>,
    defines: Option<Rc<str>>,
}

impl Repeats {
    /// The defines of `lights` and `constants` ([`defines`], written once for them) if they
    /// are those of the call before; else `None`, and they are remembered.
    pub(super) fn check(&mut self, lights: &[GpuLight], constants: Constants) -> Option<Rc<str>> {
        let same =
            (self.last.as_ref()).is_some_and(|(l, c)| l.as_slice() == lights && *c == constants);
        if !same {
            self.last = Some((lights.to_vec(), constants));
            self.defines = None;
            return None;
        }
        if self.defines.is_none() {
            self.defines = defines(lights, &constants).map(Rc::from);
        }
        self.defines.clone()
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
    fn the_defines_sum_one_term_a_light_name_each_constant_and_refuse_what_glsl_cannot_write() {
        let two = [a_light(1.0), a_light(2.0)];
        let constants = [
            ("u_exposure", Uniform::F32(1.5)),
            ("u_unrotation", Uniform::Vec2(glam::Vec2::new(1.0, -0.0))),
            ("u_ambient", Uniform::Vec3(glam::Vec3::splat(0.25))),
            ("u_specular_occlusion", Uniform::Bool(true)),
        ];
        let d = defines(&two, &constants).unwrap();
        let lines: Vec<&str> = d.lines().collect();
        assert!(lines[0].starts_with("LIGHTS_COMPILED_IN (light_term(Light(vec4(1.0, "));
        assert_eq!(lines[0].matches("light_term(").count(), 2);
        assert_eq!(lines[0].matches(" + ").count(), 1);
        assert_eq!(
            &lines[1..],
            [
                "CONSTANTS_COMPILED_IN 1",
                "C_EXPOSURE 1.5",
                "C_UNROTATION vec2(1.0, -0.0)",
                "C_AMBIENT vec3(0.25, 0.25, 0.25)",
                "C_SPECULAR_OCCLUSION true",
            ]
        );
        let none = defines(&[], &constants).unwrap();
        assert!(none.starts_with("LIGHTS_COMPILED_IN vec3(0.0)\n"), "{none}");
        let mut bad = a_light(1.0);
        bad.cube[3] = f32::NAN;
        assert_eq!(defines(&[bad], &[]), None);
        bad.cube[3] = f32::INFINITY;
        assert_eq!(defines(&[a_light(1.0), bad], &[]), None);
        assert_eq!(defines(&two, &[("u_white", Uniform::F32(f32::NAN))]), None);
    }

    #[test]
    fn defines_are_used_from_their_second_call_until_they_change() {
        let mut r = Repeats::default();
        let exposure = |v| vec![("u_exposure", Uniform::F32(v))];
        let (a, b) = ([a_light(1.0)], [a_light(2.0)]);
        assert!(r.check(&a, exposure(1.0)).is_none());
        let first = r.check(&a, exposure(1.0)).expect("repeated");
        let again = r.check(&a, exposure(1.0)).unwrap();
        assert!(Rc::ptr_eq(&first, &again), "made once");
        assert!(r.check(&b, exposure(1.0)).is_none());
        assert!(
            r.check(&a, exposure(1.0)).is_none(),
            "changed back: a first call again"
        );
        assert_eq!(*r.check(&a, exposure(1.0)).unwrap(), *first);
        assert!(r.check(&a, exposure(2.0)).is_none(), "a constant changed");
        let mut bad = a_light(1.0);
        bad.cube[3] = f32::INFINITY;
        assert!(r.check(&[bad], vec![]).is_none());
        assert!(r.check(&[bad], vec![]).is_none(), "nothing to compile in");
        assert!(r.check(&a, exposure(1.0)).is_none());
    }
}
