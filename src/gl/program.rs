use super::{Gl, Texture, UniformBuffer};
use crate::error::{Error, Result};
use glow::HasContext;
use std::cell::RefCell;
use std::collections::HashMap;

/// One GLSL file: its name (for error messages) and its text.
#[derive(Clone, Debug, PartialEq)]
pub struct ShaderSource {
    /// File name under `shaders/`, e.g. `lighting.frag`.
    pub name: &'static str,
    /// The GLSL text.
    pub text: std::borrow::Cow<'static, str>,
}

/// Rewrites a driver log's `S:L(C)` positions (Mesa's form: source string S, line L) into
/// `file:L:C`, using the `#line` numbering of [`resolve_includes`].
fn name_positions(log: &str, main: &str, library: &[ShaderSource]) -> String {
    log.lines()
        .map(|line| {
            let rest = line.trim_start();
            let digits = |s: &str| s.chars().take_while(|c| c.is_ascii_digit()).count();
            let a = digits(rest);
            if a == 0 || !rest[a..].starts_with(':') {
                return line.to_string();
            }
            let after = &rest[a + 1..];
            let b = digits(after);
            if b == 0 || !after[b..].starts_with('(') {
                return line.to_string();
            }
            let close = match after[b..].find(')') {
                Some(c) => b + c,
                None => return line.to_string(),
            };
            let source: usize = rest[..a].parse().unwrap_or(0);
            let file = if source == 0 {
                main
            } else {
                library.get(source - 1).map_or(main, |s| s.name)
            };
            format!(
                "{file}:{}:{}{}",
                &after[..b],
                &after[b + 1..close],
                &after[close + 1..]
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// An owned, linked shader program with a cache of uniform locations.
pub struct Program {
    gl: Gl,
    raw: glow::Program,
    name: String,
    locations: RefCell<HashMap<&'static str, Option<glow::UniformLocation>>>,
    /// Every sampler the program uses, with the texture unit it was given at link time.
    samplers: Vec<(String, u32)>,
    /// Every uniform block the program uses, with the binding point it was given.
    blocks: Vec<(String, u32)>,
}

/// Puts `#define NAME VALUE` lines (`"NAME VALUE"`) right after the `#version` line of a resolved
/// source, then `#line 2 0`, so that the driver still numbers the following lines as the file
/// does. Done after [`resolve_includes`], whose `#line` directives count the file's own lines.
fn insert_defines(resolved: &str, defines: &[&str]) -> String {
    if defines.is_empty() {
        return resolved.to_string();
    }
    let (first, rest) = resolved.split_once('\n').unwrap_or((resolved, ""));
    let mut text = format!("{first}\n");
    for d in defines {
        text.push_str(&format!("#define {d}\n"));
    }
    text.push_str("#line 2 0\n");
    text.push_str(rest);
    text
}

/// Replaces each `#include "file"` line with that file's text (from `library`), wrapped in
/// `#line` directives so the driver's line numbers still point into the right file: source string
/// number 0 is the including file, 1 + i the i-th library file. Included files may include
/// others; each file is spliced in once (a second `#include` of it is dropped), so two files
/// can share a third.
fn resolve_includes(src: &ShaderSource, library: &[ShaderSource]) -> Result<String> {
    let mut out = String::with_capacity(src.text.len() * 2);
    let mut seen = Vec::new();
    splice(src, 0, library, &mut seen, &mut out)?;
    Ok(out)
}

fn splice(
    src: &ShaderSource,
    number: usize,
    library: &[ShaderSource],
    seen: &mut Vec<usize>,
    out: &mut String,
) -> Result<()> {
    for (n, line) in src.text.lines().enumerate() {
        let Some(rest) = line.trim_start().strip_prefix("#include") else {
            out.push_str(line);
            out.push('\n');
            continue;
        };
        // `#include "file"`, a `// comment` after it allowed.
        let file = rest
            .split("//")
            .next()
            .unwrap_or("")
            .trim()
            .trim_matches('"');
        let (index, inc) = library
            .iter()
            .enumerate()
            .find(|(_, s)| s.name == file)
            .ok_or_else(|| Error::Shader {
                name: src.name.to_string(),
                stage: "compile",
                log: format!("{}:{}: #include of unknown file {file:?}", src.name, n + 1),
            })?;
        if !seen.contains(&index) {
            seen.push(index);
            out.push_str(&format!("#line 1 {}\n", index + 1));
            splice(inc, index + 1, library, seen, out)?;
        }
        out.push_str(&format!("#line {} {number}\n", n + 2));
    }
    Ok(())
}

impl Program {
    /// Compiles and links a vertex and a fragment shader. `library` holds the files they may
    /// `#include`; `defines` (`"NAME VALUE"`) are put into both stages after `#version`. Errors
    /// carry the file name, the line and the driver's log.
    ///
    /// Every sampler the program uses gets its own texture unit and every uniform block its own
    /// binding point, here, once: passes bind textures by sampler name ([`Program::texture`])
    /// and keep no unit tables.
    pub fn new(
        gl: &Gl,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
        library: &[ShaderSource],
        defines: &[&str],
    ) -> Result<Self> {
        // SAFETY: shader/program object creation and queries on the current context.
        unsafe {
            let raw = gl.create_program().map_err(Error::Gl)?;
            let mut program = Program {
                gl: gl.clone(),
                raw,
                name: format!("{} + {}", vertex.name, fragment.name),
                locations: RefCell::new(HashMap::new()),
                samplers: Vec::new(),
                blocks: Vec::new(),
            };
            let mut shaders = Vec::new();
            for (stage, src) in [
                (glow::VERTEX_SHADER, vertex),
                (glow::FRAGMENT_SHADER, fragment),
            ] {
                let text = insert_defines(&resolve_includes(src, library)?, defines);
                let shader = gl.create_shader(stage).map_err(Error::Gl)?;
                gl.shader_source(shader, &text);
                gl.compile_shader(shader);
                if !gl.get_shader_compile_status(shader) {
                    let log = name_positions(&gl.get_shader_info_log(shader), src.name, library);
                    gl.delete_shader(shader);
                    for s in shaders {
                        gl.delete_shader(s);
                    }
                    return Err(Error::Shader {
                        name: src.name.to_string(),
                        stage: "compile",
                        log,
                    });
                }
                gl.attach_shader(raw, shader);
                shaders.push(shader);
            }
            gl.link_program(raw);
            for s in shaders {
                gl.detach_shader(raw, s);
                gl.delete_shader(s);
            }
            if !gl.get_program_link_status(raw) {
                return Err(Error::Shader {
                    name: program.name.clone(),
                    stage: "link",
                    log: gl.get_program_info_log(raw),
                });
            }
            program.assign_units();
            Ok(program)
        }
    }

    /// Gives each active sampler uniform a texture unit (in declaration order) and each active
    /// uniform block a binding point.
    fn assign_units(&mut self) {
        let gl = &self.gl;
        // SAFETY: queries and uniform setters on the linked program we own, bound here.
        unsafe {
            gl.use_program(Some(self.raw));
            for i in 0..gl.get_active_uniforms(self.raw) {
                let Some(u) = gl.get_active_uniform(self.raw, i) else {
                    continue;
                };
                if is_sampler(u.utype) {
                    let unit = self.samplers.len() as u32;
                    let loc = gl.get_uniform_location(self.raw, &u.name);
                    gl.uniform_1_i32(loc.as_ref(), unit as i32);
                    self.samplers.push((u.name, unit));
                }
            }
            let blocks = gl.get_program_parameter_i32(self.raw, glow::ACTIVE_UNIFORM_BLOCKS);
            for i in 0..blocks.max(0) as u32 {
                let name = gl.get_active_uniform_block_name(self.raw, i);
                gl.uniform_block_binding(self.raw, i, i);
                self.blocks.push((name, i));
            }
            gl.use_program(None);
        }
    }

    /// Binds `texture` to the unit of the sampler uniform `name`. A sampler the program does not
    /// use is skipped, as GL skips absent uniforms. Resets the unit's sampler object, so that a
    /// [`Program::texture_with`] of an earlier draw does not leak into this one.
    pub fn texture(&self, name: &str, texture: &Texture) {
        self.texture_with(name, texture, None);
    }

    /// As [`Program::texture`], sampled through `sampler` (e.g. raw depth from a comparison map).
    pub fn texture_with(&self, name: &str, texture: &Texture, sampler: Option<&Sampler>) {
        if let Some((_, unit)) = self.samplers.iter().find(|(n, _)| n == name) {
            texture.bind(*unit);
            // SAFETY: binding a sampler object we own (or none) to a valid unit.
            unsafe { self.gl.bind_sampler(*unit, sampler.map(|s| s.raw)) };
        }
    }

    /// Binds `buffer` to the uniform block `name`, if the program uses it.
    pub fn block(&self, name: &str, buffer: &UniformBuffer) {
        if let Some((_, binding)) = self.blocks.iter().find(|(n, _)| n == name) {
            buffer.bind(*binding);
        }
    }

    /// Makes this the current program.
    pub fn bind(&self) {
        // SAFETY: using a linked program we own.
        unsafe { self.gl.use_program(Some(self.raw)) }
    }

    fn location(&self, name: &'static str) -> Option<glow::UniformLocation> {
        let mut cache = self.locations.borrow_mut();
        // SAFETY: a query on a linked program we own.
        *cache
            .entry(name)
            .or_insert_with(|| unsafe { self.gl.get_uniform_location(self.raw, name) })
    }

    /// Sets a uniform of the bound program to `value`, by its type.
    pub fn set(&self, name: &'static str, value: Uniform) {
        match value {
            Uniform::F32(v) => self.set_f32(name, v),
            Uniform::Vec2(v) => self.set_vec2(name, v),
            Uniform::Vec3(v) => self.set_vec3(name, v),
            Uniform::Bool(v) => self.set_i32(name, v as i32),
        }
    }

    /// Sets an `int` or sampler uniform of the bound program (absent uniforms are ignored, as GL does).
    pub fn set_i32(&self, name: &'static str, v: i32) {
        // SAFETY: the program is bound by the caller; a None location is a no-op.
        unsafe { self.gl.uniform_1_i32(self.location(name).as_ref(), v) }
    }

    /// Sets a `uint` uniform of the bound program.
    pub fn set_u32(&self, name: &'static str, v: u32) {
        // SAFETY: as set_i32.
        unsafe { self.gl.uniform_1_u32(self.location(name).as_ref(), v) }
    }

    /// Sets an `ivec2` uniform of the bound program.
    pub fn set_ivec2(&self, name: &'static str, v: [i32; 2]) {
        // SAFETY: as set_i32.
        unsafe {
            self.gl
                .uniform_2_i32(self.location(name).as_ref(), v[0], v[1])
        }
    }

    /// Sets a `float` uniform of the bound program.
    pub fn set_f32(&self, name: &'static str, v: f32) {
        // SAFETY: as set_i32.
        unsafe { self.gl.uniform_1_f32(self.location(name).as_ref(), v) }
    }

    /// Sets a `vec2` uniform of the bound program.
    pub fn set_vec2(&self, name: &'static str, v: glam::Vec2) {
        // SAFETY: as set_i32.
        unsafe {
            self.gl
                .uniform_2_f32(self.location(name).as_ref(), v.x, v.y)
        }
    }

    /// Sets a `vec3` uniform of the bound program.
    pub fn set_vec3(&self, name: &'static str, v: glam::Vec3) {
        // SAFETY: as set_i32.
        unsafe {
            self.gl
                .uniform_3_f32(self.location(name).as_ref(), v.x, v.y, v.z)
        }
    }

    /// Sets a `vec4` uniform of the bound program.
    pub fn set_vec4(&self, name: &'static str, v: glam::Vec4) {
        // SAFETY: as set_i32.
        unsafe {
            self.gl
                .uniform_4_f32(self.location(name).as_ref(), v.x, v.y, v.z, v.w)
        }
    }

    /// Sets a `mat4` uniform of the bound program (column-major, as glam stores it).
    pub fn set_mat4(&self, name: &'static str, m: &glam::Mat4) {
        // SAFETY: as set_i32.
        unsafe {
            self.gl.uniform_matrix_4_f32_slice(
                self.location(name).as_ref(),
                false,
                &m.to_cols_array(),
            )
        }
    }

    /// Sets a `mat4[]` uniform of the bound program (`name` is the array's, e.g. `u_vp`; GL
    /// reports array locations as `u_vp[0]`).
    pub fn set_mat4_array(&self, name: &'static str, m: &[glam::Mat4]) {
        let data: Vec<f32> = m.iter().flat_map(|m| m.to_cols_array()).collect();
        // SAFETY: as set_i32; the slice holds whole matrices.
        unsafe {
            self.gl
                .uniform_matrix_4_f32_slice(self.location(name).as_ref(), false, &data)
        }
    }

    /// Sets a `vec3[]` uniform of the bound program.
    pub fn set_vec3_array(&self, name: &'static str, v: &[glam::Vec3]) {
        let data: Vec<f32> = v.iter().flat_map(|v| v.to_array()).collect();
        // SAFETY: as set_i32.
        unsafe {
            self.gl
                .uniform_3_f32_slice(self.location(name).as_ref(), &data)
        }
    }

    /// Sets a `vec4[]` uniform of the bound program.
    pub fn set_vec4_array(&self, name: &'static str, v: &[glam::Vec4]) {
        let data: Vec<f32> = v.iter().flat_map(|v| v.to_array()).collect();
        // SAFETY: as set_i32.
        unsafe {
            self.gl
                .uniform_4_f32_slice(self.location(name).as_ref(), &data)
        }
    }

    /// Sets a `mat3` uniform of the bound program.
    pub fn set_mat3(&self, name: &'static str, m: &glam::Mat3) {
        // SAFETY: as set_i32.
        unsafe {
            self.gl.uniform_matrix_3_f32_slice(
                self.location(name).as_ref(),
                false,
                &m.to_cols_array(),
            )
        }
    }
}

fn is_sampler(utype: u32) -> bool {
    matches!(
        utype,
        glow::SAMPLER_2D
            | glow::SAMPLER_2D_SHADOW
            | glow::SAMPLER_2D_ARRAY
            | glow::SAMPLER_2D_ARRAY_SHADOW
            | glow::SAMPLER_CUBE
            | glow::SAMPLER_CUBE_SHADOW
            | glow::SAMPLER_3D
            | glow::SAMPLER_2D_MULTISAMPLE
            | glow::INT_SAMPLER_2D
            | glow::UNSIGNED_INT_SAMPLER_2D
    )
}

/// An owned sampler object: sampling parameters that override a texture's own for one unit.
pub struct Sampler {
    gl: Gl,
    raw: glow::Sampler,
}

/// A uniform's value: set on a program ([`Program::set`]), or written into one as a constant
/// (the lighting pass's frame compiled in).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Uniform {
    /// `float`.
    F32(f32),
    /// `vec2`.
    Vec2(glam::Vec2),
    /// `vec3`.
    Vec3(glam::Vec3),
    /// `bool` (set as an int).
    Bool(bool),
}

impl Sampler {
    /// Reads a depth texture's stored values (no comparison), nearest, clamped: for showing
    /// a shadow map.
    pub fn raw_depth(gl: &Gl) -> Result<Self> {
        Self::new(gl, glow::NEAREST, Some(glow::NONE))
    }

    /// Bilinear, no mipmaps, clamped to the edge: for reading a nearest-filtered target
    /// between its texels.
    pub fn linear_clamped(gl: &Gl) -> Result<Self> {
        Self::new(gl, glow::LINEAR, None)
    }

    /// Clamped to the edge, `filter` both ways, and the comparison mode if given.
    fn new(gl: &Gl, filter: u32, compare: Option<u32>) -> Result<Self> {
        // SAFETY: object creation and parameters on an object we own.
        unsafe {
            let raw = gl.create_sampler().map_err(Error::Gl)?;
            if let Some(mode) = compare {
                gl.sampler_parameter_i32(raw, glow::TEXTURE_COMPARE_MODE, mode as i32);
            }
            gl.sampler_parameter_i32(raw, glow::TEXTURE_MIN_FILTER, filter as i32);
            gl.sampler_parameter_i32(raw, glow::TEXTURE_MAG_FILTER, filter as i32);
            for w in [glow::TEXTURE_WRAP_S, glow::TEXTURE_WRAP_T] {
                gl.sampler_parameter_i32(raw, w, glow::CLAMP_TO_EDGE as i32);
            }
            Ok(Sampler {
                gl: gl.clone(),
                raw,
            })
        }
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // SAFETY: deleting the object we own, once.
        unsafe { self.gl.delete_sampler(self.raw) }
    }
}

impl Drop for Program {
    fn drop(&mut self) {
        // SAFETY: deleting the object we own, once.
        unsafe { self.gl.delete_program(self.raw) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn includes_are_spliced_with_line_directives() {
        let lib = [ShaderSource {
            name: "brdf.glsl",
            text: "float f() { return 1.0; }".into(),
        }];
        let src = ShaderSource {
            name: "x.frag",
            text: "#version 330 core\n#include \"brdf.glsl\"\nvoid main() {}".into(),
        };
        let out = resolve_includes(&src, &lib).unwrap();
        assert_eq!(
            out,
            "#version 330 core\n#line 1 1\nfloat f() { return 1.0; }\n#line 3 0\nvoid main() {}\n"
        );
        let bad = ShaderSource {
            name: "y.frag",
            text: "#include \"nope.glsl\"".into(),
        };
        assert!(resolve_includes(&bad, &lib).is_err());
    }

    /// (source string, line) of each line of `text` as a GLSL compiler numbers them, following
    /// `#line L S` directives (the line after `#line L` is line L).
    fn numbered(text: &str) -> Vec<(usize, usize, &str)> {
        let (mut source, mut line) = (0, 1);
        let mut out = Vec::new();
        for l in text.lines() {
            if let Some(rest) = l.strip_prefix("#line ") {
                let mut parts = rest.split_whitespace();
                line = parts.next().unwrap().parse().unwrap();
                source = parts.next().map_or(source, |s| s.parse().unwrap());
                continue;
            }
            out.push((source, line, l));
            line += 1;
        }
        out
    }

    #[test]
    fn defines_and_includes_together_keep_every_line_number_true() {
        // Two library files, the second including the first (so the main file's second
        // include of it is dropped).
        let lib = [
            ShaderSource {
                name: "brdf.glsl",
                text: "// lib 1\nfloat lib2() { return 1.0; }\n// lib 3".into(),
            },
            ShaderSource {
                name: "surface.glsl",
                text: "// sub 1\n#include \"brdf.glsl\"\n// sub 3".into(),
            },
        ];
        let src = ShaderSource {
            name: "x.frag",
            text: "#version 330 core\n// main 2\n#include \"surface.glsl\"\n// main 4\n#include \"brdf.glsl\"\nvoid main() {} // main 6"
                .into(),
        };
        let text = insert_defines(
            &resolve_includes(&src, &lib).unwrap(),
            &["MATERIAL_LAYER 1", "BLUR 0"],
        );
        for (source, line, l) in numbered(&text) {
            if let Some(at) = l.find("main ") {
                assert_eq!(
                    (source, line),
                    (0, l[at + 5..].trim().parse().unwrap()),
                    "{l}"
                );
            }
            for (tag, file) in [("// lib", 1), ("// sub", 2)] {
                if let Some(at) = l.find(tag) {
                    let n: usize = l[at + tag.len() + 1..]
                        .chars()
                        .take(1)
                        .collect::<String>()
                        .parse()
                        .unwrap();
                    assert_eq!((source, line), (file, n), "{l}");
                }
            }
        }
        assert_eq!(text.matches("// lib 1").count(), 1, "{text}");
        assert!(text.starts_with("#version 330 core\n#define MATERIAL_LAYER 1\n#define BLUR 0\n"));
    }

    #[test]
    fn driver_positions_become_file_and_line() {
        let lib = [ShaderSource {
            name: "brdf.glsl",
            text: "".into(),
        }];
        let log = "0:12(5): error: syntax error\n1:3(1): warning: unused\nplain line";
        assert_eq!(
            name_positions(log, "lighting.frag", &lib),
            "lighting.frag:12:5: error: syntax error\nbrdf.glsl:3:1: warning: unused\nplain line"
        );
    }
}
