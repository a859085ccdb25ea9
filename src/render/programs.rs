//! The shader programs: the GLSL files ([`Shaders`]), each pass's programs declared as typed
//! [`Shader`]s with the `#define`s they vary by, and the cache that compiles each variant
//! ([`ProgramKey`]) on first use ([`Programs`]).
//!
//! A pass names its shaders as Rust items (`static TONEMAP: Shader = …`), so a misspelt
//! program is a compile error; it picks a variant from its own settings
//! (`TONEMAP.variant(&[operator])`), which becomes `#define OPERATOR 3`, and gets it with
//! [`Programs::get`], which returns the driver's error with the file and line, never panics.

use super::PASSES;
use crate::error::{Error, Result};
use crate::gl::{Gl, Program, ShaderSource};
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

/// A `#define` a shader varies by, and the values its pass may give it.
#[derive(Debug)]
pub struct Define {
    /// The macro's name, e.g. `OPERATOR`.
    pub name: &'static str,
    /// The values it takes.
    pub values: &'static [i32],
}

impl Define {
    /// A define that is off or on: 0 or 1.
    pub const fn flag(name: &'static str) -> Self {
        Define {
            name,
            values: &[0, 1],
        }
    }
}

/// At most this many varying `#define`s per shader.
const MAX_DEFINES: usize = 9;

/// One shader program before its variant is chosen: a vertex and a fragment file under
/// `shaders/`, `#define`s it is always compiled with, and those it varies by.
#[derive(Debug)]
pub struct Shader {
    /// Unique among the renderer's shaders: for logs and error messages.
    pub name: &'static str,
    /// Vertex shader file.
    pub vertex: &'static str,
    /// Fragment shader file.
    pub fragment: &'static str,
    /// `#define` lines (`"NAME VALUE"`) every variant has.
    pub fixed: &'static [&'static str],
    /// The `#define`s the variants differ by: every combination of their values is a variant.
    pub defines: &'static [Define],
}

impl Shader {
    /// A fullscreen shader: `fullscreen.vert` and `fragment`, one variant.
    pub const fn fullscreen(name: &'static str, fragment: &'static str) -> Self {
        Self::new(name, "fullscreen.vert", fragment)
    }

    /// A shader of `vertex` and `fragment`, one variant.
    pub const fn new(name: &'static str, vertex: &'static str, fragment: &'static str) -> Self {
        Shader {
            name,
            vertex,
            fragment,
            fixed: &[],
            defines: &[],
        }
    }

    /// The same, always compiled with `fixed` (`"NAME VALUE"`).
    pub const fn fixed(self, fixed: &'static [&'static str]) -> Self {
        Shader { fixed, ..self }
    }

    /// The same, varying by `defines` (at most nine).
    pub const fn varying(self, defines: &'static [Define]) -> Self {
        assert!(
            defines.len() <= MAX_DEFINES,
            "at most nine varying #defines"
        );
        Shader { defines, ..self }
    }

    /// Its only variant (a shader that varies by nothing).
    pub fn plain(&'static self) -> ProgramKey {
        self.variant(&[])
    }

    /// The variant with `values`, one per varying define, in order. A value the shader does
    /// not declare makes a key that [`Programs::get`] refuses (with an error, not a panic).
    pub fn variant(&'static self, values: &[i32]) -> ProgramKey {
        let mut v = [0; MAX_DEFINES];
        for (slot, value) in v.iter_mut().zip(values) {
            *slot = *value;
        }
        ProgramKey {
            shader: self,
            values: v,
            count: values.len() as u8,
        }
    }

    /// The variants that give each define each of its values, the others at their first: every
    /// `#if` branch of the file compiled at least once, with a sum of the defines' values
    /// instead of their product (`FUSED`: 16 of 1728).
    pub fn covering_variants(&'static self) -> Vec<ProgramKey> {
        let first: Vec<i32> = self.defines.iter().map(|d| d.values[0]).collect();
        let mut out = vec![self.variant(&first)];
        for (i, d) in self.defines.iter().enumerate() {
            for v in &d.values[1..] {
                let mut values = first.clone();
                values[i] = *v;
                out.push(self.variant(&values));
            }
        }
        out
    }

    /// Every variant: each combination of the varying defines' values.
    pub fn variants(&'static self) -> Vec<ProgramKey> {
        let mut all = vec![Vec::new()];
        for d in self.defines {
            all = all
                .iter()
                .flat_map(|prefix| {
                    d.values.iter().map(move |v| {
                        let mut p: Vec<i32> = prefix.clone();
                        p.push(*v);
                        p
                    })
                })
                .collect();
        }
        all.iter().map(|values| self.variant(values)).collect()
    }
}

/// One program: a [`Shader`] and a value for each define it varies by.
#[derive(Clone, Copy, Debug)]
pub struct ProgramKey {
    shader: &'static Shader,
    values: [i32; MAX_DEFINES],
    count: u8,
}

impl PartialEq for ProgramKey {
    fn eq(&self, other: &Self) -> bool {
        self.shader.name == other.shader.name
            && self.count == other.count
            && self.values == other.values
    }
}

impl Eq for ProgramKey {}

impl std::hash::Hash for ProgramKey {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.shader.name.hash(state);
        self.values.hash(state);
        self.count.hash(state);
    }
}

impl ProgramKey {
    /// The shader it is a variant of.
    pub fn shader(&self) -> &'static Shader {
        self.shader
    }

    /// Every `#define` line it is compiled with: the fixed ones, then one per varying define.
    pub fn defines(&self) -> Vec<String> {
        let fixed = self.shader.fixed.iter().map(|d| d.to_string());
        let varying = self
            .shader
            .defines
            .iter()
            .zip(&self.values[..self.count as usize])
            .map(|(d, v)| format!("{} {v}", d.name));
        fixed.chain(varying).collect()
    }

    /// Whether its values are one of its shader's variants.
    fn is_declared(&self) -> bool {
        let d = self.shader.defines;
        d.len() == self.count as usize
            && d.iter()
                .zip(&self.values)
                .all(|(d, v)| d.values.contains(v))
    }
}

impl std::fmt::Display for ProgramKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.shader.name)?;
        let d = self.defines();
        let varying = &d[self.shader.fixed.len()..];
        if !varying.is_empty() {
            write!(f, " [{}]", varying.join(", "))?;
        }
        Ok(())
    }
}

/// The GLSL sources: built into the binary (every file of `shaders/`, so it runs from any
/// folder), or read from a folder (`pbr-gl view --watch-shaders` reloads them while it runs).
#[derive(Clone, Debug, PartialEq)]
pub struct Shaders {
    files: Vec<ShaderSource>,
}

/// Every file under `shaders/`, listed by `build.rs`.
const BUILTIN: &[(&str, &str)] = include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

impl Shaders {
    /// The sources compiled into the binary.
    pub fn builtin() -> Self {
        Shaders {
            files: BUILTIN
                .iter()
                .map(|(name, text)| ShaderSource {
                    name,
                    text: std::borrow::Cow::Borrowed(text),
                })
                .collect(),
        }
    }

    /// The same files read from `dir` (e.g. the checkout's `shaders/`).
    pub fn load_dir(dir: &std::path::Path) -> Result<Self> {
        let mut files = Vec::new();
        for f in Self::builtin().files {
            let path = dir.join(f.name);
            let bytes =
                crate::input::read_limited(&path, 1 << 20, "a shader").map_err(|source| {
                    Error::Read {
                        path: path.clone(),
                        source,
                    }
                })?;
            let text = String::from_utf8(bytes).map_err(|_| Error::Shader {
                name: f.name.to_string(),
                stage: "read",
                log: format!("{} is not UTF-8 text", path.display()),
            })?;
            files.push(ShaderSource {
                name: f.name,
                text: text.into(),
            });
        }
        Ok(Shaders { files })
    }

    /// Every file: its name and text.
    pub fn files(&self) -> impl Iterator<Item = (&'static str, &str)> + '_ {
        self.files.iter().map(|f| (f.name, &*f.text))
    }

    /// The file names, for watching.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.files.iter().map(|f| f.name)
    }

    fn get(&self, name: &str) -> Result<&ShaderSource> {
        self.files
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| Error::Shader {
                name: name.to_string(),
                stage: "find",
                log: format!("no file {name:?} under shaders/"),
            })
    }

    /// The files that others `#include` (`*.glsl`).
    fn library(&self) -> Vec<ShaderSource> {
        self.files
            .iter()
            .filter(|f| f.name.ends_with(".glsl"))
            .cloned()
            .collect()
    }

    /// Compiles and links one program, with more `#define` lines (`extra`, one a line) if
    /// given.
    pub fn program(&self, gl: &Gl, key: &ProgramKey, extra: Option<&str>) -> Result<Program> {
        let defines = key.defines();
        let mut defines: Vec<&str> = defines.iter().map(String::as_str).collect();
        defines.extend(extra.into_iter().flat_map(str::lines));
        Program::new(
            gl,
            self.get(key.shader.vertex)?,
            self.get(key.shader.fragment)?,
            &self.library(),
            &defines,
        )
    }
}

/// Every variant of every pass's shaders, compiled when first asked for. A plain frame draws
/// with 8 of them (`tests/startup.rs`): SSAO, the environment, FXAA, the teaching views, the
/// bench's floor and the other shading and tone-map variants wait until used, where linking
/// them all at start-up cost llvmpipe about 0.2 s without a shader cache
/// (docs/performance.md). [`Programs::compile`] compiles every define's every value of every
/// shader; a shader reload ([`Programs::recompile`]) too, to report an error in any file's
/// any branch, and every variant in use.
pub struct Programs {
    gl: Gl,
    shaders: Shaders,
    /// Every variant the passes declare ([`super::PassInfo::programs`]).
    declared: Vec<ProgramKey>,
    compiled: RefCell<HashMap<ProgramKey, Rc<Program>>>,
    /// Variants compiled with one more `#define` ([`Programs::get_with`]), the most recently
    /// used last, at most [`WITH_DEFINE`] of them.
    with_define: RefCell<Vec<WithDefine>>,
}

/// A program compiled with a `#define` of its own: its key, the define, the program.
type WithDefine = (ProgramKey, Rc<str>, Rc<Program>);

/// How many programs compiled with a `#define` of their own ([`Programs::get_with`]: a
/// frame's lights and constants compiled in) are kept: a light set that stops changing again
/// and again gets programs each time, and only the last few can come back. A frame draws
/// with up to four (the forward frame's mesh groups).
pub const WITH_DEFINE: usize = 8;

impl Programs {
    /// The sources the programs are compiled from.
    pub fn shaders(&self) -> &Shaders {
        &self.shaders
    }

    /// Knows every variant that [`PASSES`] declare and compiles none yet.
    pub fn lazy(gl: &Gl, shaders: &Shaders) -> Self {
        let declared = PASSES
            .iter()
            .flat_map(|info| info.programs)
            .flat_map(|shader| shader.variants())
            .collect();
        Programs {
            gl: gl.clone(),
            shaders: shaders.clone(),
            declared,
            compiled: RefCell::new(HashMap::new()),
            with_define: RefCell::new(Vec::new()),
        }
    }

    /// Compiles, for every shader that [`PASSES`] declare, the variants that give each of its
    /// defines each of its values ([`Shader::covering_variants`]: every `#if` branch of every
    /// file). On an error (with the file and line) nothing is returned: shader reloading keeps
    /// the last good set.
    pub fn compile(gl: &Gl, shaders: &Shaders) -> Result<Self> {
        let programs = Self::lazy(gl, shaders);
        let mut seen = std::collections::HashSet::new();
        for info in PASSES {
            for shader in info.programs.iter().filter(|s| seen.insert(s.name)) {
                for key in shader.covering_variants() {
                    programs.get(key)?;
                }
            }
        }
        Ok(programs)
    }

    /// As [`Programs::compile`] (so that an error in any file is reported), and every variant
    /// that `previous` had compiled (with a define of its own too), then keeps only those:
    /// shader reloading replaces each live program, and leaves their number as it was (the
    /// viewer's soak counts GL objects).
    pub fn recompile(gl: &Gl, shaders: &Shaders, previous: &Programs) -> Result<Self> {
        let programs = Self::compile(gl, shaders)?;
        let used: Vec<ProgramKey> = previous.compiled.borrow().keys().copied().collect();
        for key in &used {
            programs.get(*key)?;
        }
        for (key, define, _) in previous.with_define.borrow().iter() {
            programs.get_with(*key, define)?;
        }
        programs
            .compiled
            .borrow_mut()
            .retain(|key, _| used.contains(key));
        Ok(programs)
    }

    /// The program `key`, compiled now if no draw has used it yet. A compile or link error is
    /// returned with the file and line; a key its shader does not declare (a value outside a
    /// define's list, or a shader no pass lists in its [`super::PassInfo`]) is an error too.
    pub fn get(&self, key: ProgramKey) -> Result<Rc<Program>> {
        if let Some(p) = self.compiled.borrow().get(&key) {
            return Ok(p.clone());
        }
        let program = self.compile_one(key, None)?;
        self.compiled.borrow_mut().insert(key, program.clone());
        Ok(program)
    }

    /// The program `key` with more `#define` lines (`"NAME VALUE"`, one a line, text the pass
    /// made: its frame compiled in), compiled now unless one of the last [`WITH_DEFINE`] asked
    /// for was the same; the least recently used beyond them is deleted.
    pub fn get_with(&self, key: ProgramKey, define: &str) -> Result<Rc<Program>> {
        let mut kept = self.with_define.borrow_mut();
        let found = kept
            .iter()
            .position(|(k, d, _)| *k == key && **d == *define);
        let entry = match found {
            Some(i) => kept.remove(i),
            None => (key, define.into(), self.compile_one(key, Some(define))?),
        };
        let program = entry.2.clone();
        kept.push(entry);
        if kept.len() > WITH_DEFINE {
            kept.remove(0);
        }
        Ok(program)
    }

    /// How many programs with a `#define` of their own are kept ([`Programs::get_with`]).
    pub fn compiled_with_define(&self) -> usize {
        self.with_define.borrow().len()
    }

    fn compile_one(&self, key: ProgramKey, extra: Option<&str>) -> Result<Rc<Program>> {
        if !key.is_declared() || !self.declared.contains(&key) {
            return Err(Error::Invalid {
                what: "program",
                message: format!(
                    "the program {key} is not among the variants its pass declares in its \
                     PassInfo: list its shader there, with every value of its defines"
                ),
            });
        }
        let start = std::time::Instant::now();
        let program = Rc::new(self.shaders.program(&self.gl, &key, extra)?);
        crate::gl::check_error(&self.gl, "compiling the shader programs")?;
        log::trace!(
            "program {key}{} compiled and linked in {:.1} ms",
            if extra.is_some() { " (+ a define)" } else { "" },
            start.elapsed().as_secs_f64() * 1e3
        );
        Ok(program)
    }

    /// How many are compiled.
    pub fn compiled(&self) -> usize {
        self.compiled.borrow().len()
    }

    /// How many the passes declare.
    pub fn len(&self) -> usize {
        self.declared.len()
    }

    /// Whether the passes declare none.
    pub fn is_empty(&self) -> bool {
        self.declared.is_empty()
    }

    /// Every declared variant, in the passes' order.
    pub fn declared(&self) -> &[ProgramKey] {
        &self.declared
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    static T: Shader = Shader::fullscreen("t", "t.frag")
        .fixed(&["STAGE 1"])
        .varying(&[
            Define {
                name: "A",
                values: &[0, 1],
            },
            Define {
                name: "B",
                values: &[1, 16, 32],
            },
        ]);

    #[test]
    fn variants_are_every_combination_and_become_defines() {
        let all = T.variants();
        assert_eq!(all.len(), 6);
        assert_eq!(all[5].defines(), ["STAGE 1", "A 1", "B 32"]);
        assert_eq!(T.variant(&[1, 16]).to_string(), "t [A 1, B 16]");
        assert!(all.iter().all(ProgramKey::is_declared));
        assert!(!T.variant(&[1, 2]).is_declared());
        assert!(!T.variant(&[1]).is_declared());
        assert_eq!(T.variant(&[0, 16]), all[1]);
        // Each value of each define once, the others at their first: 1 + 1 + 2.
        let covering: Vec<String> = T
            .covering_variants()
            .iter()
            .map(|k| k.to_string())
            .collect();
        assert_eq!(
            covering,
            [
                "t [A 0, B 1]",
                "t [A 1, B 1]",
                "t [A 0, B 16]",
                "t [A 0, B 32]"
            ]
        );
    }
}
