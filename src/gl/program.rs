use super::Gl;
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
}

/// Replaces each `#include "file"` line with that file's text (from `library`), wrapped in
/// `#line` directives so the driver's line numbers still point into the right file: source string
/// number 0 is the including file, 1 + i the i-th library file.
fn resolve_includes(src: &ShaderSource, library: &[ShaderSource]) -> Result<String> {
    let mut out = String::with_capacity(src.text.len() * 2);
    for (n, line) in src.text.lines().enumerate() {
        if let Some(rest) = line.trim_start().strip_prefix("#include") {
            let file = rest.trim().trim_matches('"');
            let (index, inc) = library
                .iter()
                .enumerate()
                .find(|(_, s)| s.name == file)
                .ok_or_else(|| Error::Shader {
                    name: src.name.to_string(),
                    stage: "compile",
                    log: format!("line {}: #include of unknown file {file:?}", n + 1),
                })?;
            out.push_str(&format!("#line 1 {}\n", index + 1));
            out.push_str(&inc.text);
            out.push_str(&format!("\n#line {} 0\n", n + 2));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(out)
}

impl Program {
    /// Compiles and links a vertex and a fragment shader. `library` holds the files they may
    /// `#include`. Errors carry the file name and the driver's log.
    pub fn new(
        gl: &Gl,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
        library: &[ShaderSource],
    ) -> Result<Self> {
        // SAFETY: shader/program object creation and queries on the current context.
        unsafe {
            let raw = gl.create_program().map_err(Error::Gl)?;
            let program = Program {
                gl: gl.clone(),
                raw,
                name: format!("{} + {}", vertex.name, fragment.name),
                locations: RefCell::new(HashMap::new()),
            };
            let mut shaders = Vec::new();
            for (stage, src) in [
                (glow::VERTEX_SHADER, vertex),
                (glow::FRAGMENT_SHADER, fragment),
            ] {
                let text = resolve_includes(src, library)?;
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
            Ok(program)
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

    /// Sets an `int` or sampler uniform of the bound program (absent uniforms are ignored, as GL does).
    pub fn set_i32(&self, name: &'static str, v: i32) {
        // SAFETY: the program is bound by the caller; a None location is a no-op.
        unsafe { self.gl.uniform_1_i32(self.location(name).as_ref(), v) }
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
