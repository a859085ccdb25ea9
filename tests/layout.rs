//! The code's shape, checked: `unsafe` only in the GL wrappers and the platform layer, no
//! function over 100 lines, a thin binary, and every pass module registered.

use std::path::{Path, PathBuf};

fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(sources(&p));
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
    out.sort();
    out
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The library's sources and the Python bindings' (python/src), which keep the same rules.
fn all_sources() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut all = sources(&src());
    all.extend(sources(&root.join("python/src")));
    all
}

/// A source file's path from the repository's root, with `/` separators.
fn from_root(f: &Path) -> String {
    f.strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .unwrap()
        .to_string_lossy()
        .replace('\\', "/")
}

/// A source file's path under `src/`, with `/` separators.
fn relative(f: &Path) -> String {
    f.strip_prefix(src())
        .unwrap()
        .to_string_lossy()
        .replace('\\', "/")
}

fn code(line: &str) -> &str {
    line.split("//").next().unwrap_or("")
}

#[test]
fn unsafe_lives_only_in_the_gl_wrappers_and_the_platform_layer() {
    let mut found = Vec::new();
    for f in all_sources() {
        let rel = from_root(&f);
        if rel.starts_with("src/gl/") || rel.starts_with("src/platform/") {
            continue;
        }
        for (i, line) in std::fs::read_to_string(&f).unwrap().lines().enumerate() {
            if code(line).contains("unsafe") {
                found.push(format!("{rel}:{}: {}", i + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "unsafe outside src/gl and src/platform:\n{}",
        found.join("\n")
    );
}

#[test]
fn no_function_is_over_100_lines_and_the_binary_is_thin() {
    let mut long = Vec::new();
    for f in all_sources() {
        let text = std::fs::read_to_string(&f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            let is_fn = [
                "fn ",
                "pub fn ",
                "pub(crate) fn ",
                "pub const fn ",
                "const fn ",
            ]
            .iter()
            .any(|p| t.starts_with(p));
            if !is_fn || line.trim_end().ends_with(';') {
                continue;
            }
            // rustfmt closes a function with `}` at the indentation of its `fn`.
            let indent = &line[..line.len() - t.len()];
            let close = format!("{indent}}}");
            if let Some(end) = lines[i..].iter().position(|l| *l == close) {
                if end > 100 {
                    long.push(format!("{}:{}: {} lines", f.display(), i + 1, end + 1));
                }
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over 100 lines:\n{}",
        long.join("\n")
    );
    let main = std::fs::read_to_string(src().join("main.rs")).unwrap();
    assert!(
        main.lines().count() < 300,
        "main.rs has {} lines",
        main.lines().count()
    );
}

#[test]
fn every_pass_module_is_registered_and_every_shader_is_used() {
    let dir = src().join("render");
    let registry = std::fs::read_to_string(dir.join("mod.rs")).unwrap();
    let mut used = String::new();
    for f in sources(&dir) {
        let text = std::fs::read_to_string(&f).unwrap();
        if text.contains("impl Pass for") {
            let module = f.file_stem().unwrap().to_string_lossy().into_owned();
            assert!(
                registry.contains(&format!("{module}::")),
                "{} implements Pass but is not in passes! of render/mod.rs",
                f.display()
            );
        }
        used.push_str(&text);
    }
    for s in pbr_gl::render::Shaders::builtin().names() {
        let included = pbr_gl::render::Shaders::builtin().names().any(|other| {
            let t = std::fs::read_to_string(
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("shaders")
                    .join(other),
            )
            .unwrap();
            t.contains(&format!("#include \"{s}\""))
        });
        assert!(
            used.contains(&format!("\"{s}\"")) || included,
            "shaders/{s} is neither in a pass's programs nor #included"
        );
    }
}

/// A source file's module path: `src/render/ssao.rs` → `["render", "ssao"]`.
fn module_of(file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src()).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    parts
}

/// The paths a file names through `crate::` and `super::` (grouped `use` items expanded one
/// level), each made absolute.
fn referenced_paths(module: &[String], text: &str) -> Vec<Vec<String>> {
    let ident = |s: &str| -> usize {
        s.char_indices()
            .find(|(_, c)| !(c.is_alphanumeric() || *c == '_'))
            .map_or(s.len(), |(i, _)| i)
    };
    let mut out = Vec::new();
    let code: String = text
        .lines()
        .map(|l| {
            let t = l.trim_start();
            if t.starts_with("//") {
                ""
            } else {
                code(l)
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let bytes = code.as_str();
    let mut i = 0;
    while i < bytes.len() {
        let rest = &bytes[i..];
        let prev_ok = i == 0 || {
            let c = bytes[..i].chars().last().unwrap();
            !(c.is_alphanumeric() || c == '_' || c == ':')
        };
        let (mut base, mut at) = if prev_ok && rest.starts_with("crate::") {
            (Vec::new(), 7)
        } else if prev_ok && rest.starts_with("super::") {
            // `super` of a mod.rs is its parent's module; of a file, the folder's.
            // (`module` is a mod.rs's own path, and a file's: one `super` pops one segment
            // either way.)
            let mut b = module.to_vec();
            let mut at = 0;
            while rest[at..].starts_with("super::") {
                b.pop();
                at += 7;
            }
            (b, at)
        } else {
            i += rest.chars().next().unwrap().len_utf8();
            continue;
        };
        loop {
            let r = &rest[at..];
            if r.starts_with('{') {
                // A group: its items' first segments.
                let end = r.find('}').unwrap_or(r.len());
                for item in r[1..end].split(',') {
                    let item = item.trim();
                    let n = ident(item);
                    if n > 0 {
                        let mut p = base.clone();
                        p.push(item[..n].to_string());
                        out.push(p);
                    }
                }
                at += end;
                break;
            }
            let n = ident(r);
            if n == 0 {
                out.push(base.clone());
                break;
            }
            base.push(r[..n].to_string());
            at += n;
            if rest[at..].starts_with("::") {
                at += 2;
            } else {
                out.push(base.clone());
                break;
            }
        }
        i += at.max(1);
    }
    out
}

/// For every module with children, the edges between its children: `a → b` where a file in
/// `a` (or below) names something in `b` (or below).
fn sibling_edges() -> std::collections::BTreeMap<Vec<String>, Vec<(String, String, String)>> {
    let files = sources(&src());
    let modules: Vec<Vec<String>> = files.iter().map(|f| module_of(f)).collect();
    let mut edges = std::collections::BTreeMap::<_, Vec<_>>::new();
    for (f, m) in files.iter().zip(&modules) {
        if m.is_empty() {
            continue; // lib.rs and main.rs declare the crate's modules
        }
        let text = std::fs::read_to_string(f).unwrap();
        for path in referenced_paths(m, &text) {
            // The longest prefix that is a module.
            let target = (0..=path.len())
                .rev()
                .map(|n| path[..n].to_vec())
                .find(|p| modules.contains(p))
                .unwrap_or_default();
            let common = m.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common < m.len() && common < target.len() {
                let rel = relative(f);
                edges.entry(m[..common].to_vec()).or_default().push((
                    m[common].clone(),
                    target[common].clone(),
                    rel,
                ));
            }
        }
    }
    edges
}

#[test]
fn no_two_modules_import_each_other_and_passes_import_no_pass() {
    let edges = sibling_edges();
    let mut cycles = Vec::new();
    for (parent, list) in &edges {
        let reaches = |from: &String, to: &String| {
            let mut seen = std::collections::BTreeSet::new();
            let mut stack = vec![from];
            while let Some(n) = stack.pop() {
                if n == to {
                    return true;
                }
                if seen.insert(n) {
                    stack.extend(list.iter().filter(|(a, _, _)| a == n).map(|(_, b, _)| b));
                }
            }
            false
        };
        for (a, b, file) in list {
            if reaches(b, a) {
                cycles.push(format!(
                    "{}: {a} → {b} (src/{file}), and {b} reaches {a} back",
                    if parent.is_empty() {
                        "crate".to_string()
                    } else {
                        parent.join("::")
                    }
                ));
            }
        }
    }
    cycles.sort();
    cycles.dedup();
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));

    // The passes of render/mod.rs's `passes!`: they share render/shared.rs, not each other.
    let registry = std::fs::read_to_string(src().join("render/mod.rs")).unwrap();
    let decl = &registry[registry.find("passes! {").unwrap()..];
    let decl = &decl[..decl.find("\n}").unwrap()];
    let passes: Vec<String> = decl
        .split(|c: char| c.is_whitespace() || c == ',' || c == '[')
        .filter_map(|w| w.split_once("::").map(|(m, _)| m.to_string()))
        .collect();
    assert!(passes.len() >= 10, "{passes:?}");
    let render = vec!["render".to_string()];
    let between: Vec<String> = edges
        .get(&render)
        .into_iter()
        .flatten()
        .filter(|(a, b, _)| passes.contains(a) && passes.contains(b))
        .map(|(a, b, f)| format!("{a} → {b} (src/{f})"))
        .collect();
    assert!(
        between.is_empty(),
        "passes importing passes (move what they share to render/shared.rs):\n{}",
        between.join("\n")
    );
}

/// Files over this many lines say why in `LONG_FILES`.
const MAX_FILE_LINES: usize = 600;

/// The files allowed past [`MAX_FILE_LINES`], each with its reason (none today).
const LONG_FILES: &[(&str, &str)] = &[];

#[test]
fn no_file_is_over_600_lines_unless_it_says_why() {
    let mut long = Vec::new();
    for f in all_sources() {
        let rel = from_root(&f);
        let n = std::fs::read_to_string(&f).unwrap().lines().count();
        if n > MAX_FILE_LINES && !LONG_FILES.iter().any(|(name, _)| *name == rel) {
            long.push(format!("{rel}: {n} lines"));
        }
    }
    for (name, why) in LONG_FILES {
        let n = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(name))
            .map(|t| t.lines().count())
            .unwrap_or(0);
        assert!(
            n > MAX_FILE_LINES,
            "{name} is {n} lines now: take it off LONG_FILES ({why})"
        );
    }
    assert!(
        long.is_empty(),
        "split these by job, or add them to LONG_FILES with the reason:\n{}",
        long.join("\n")
    );
}

/// Every `static NAME: Shader = Shader::…("name", …)` of the passes: (file, static, name).
fn shader_statics() -> Vec<(String, String, String)> {
    let mut out = Vec::new();
    for f in sources(&src().join("render")) {
        let text = std::fs::read_to_string(&f).unwrap();
        if !text.contains("impl Pass for") {
            continue; // programs.rs's own test shader
        }
        let file = f.file_name().unwrap().to_string_lossy().into_owned();
        for (i, line) in text.lines().enumerate() {
            let Some(rest) = line.trim_start().strip_prefix("static ") else {
                continue;
            };
            let Some((ident, ty)) = rest.split_once(':') else {
                continue;
            };
            if !ty.trim_start().starts_with("Shader") {
                continue;
            }
            // The name is the first string literal from here on.
            let tail: String = text.lines().skip(i).take(3).collect::<Vec<_>>().join(" ");
            let name = tail.split('"').nth(1).unwrap().to_string();
            out.push((file.clone(), ident.trim().to_string(), name));
        }
    }
    out
}

/// Programs are looked up by typed key (`Programs::get(ProgramKey)`), never by a string: a
/// name is for logs only. Each is a static of the pass that draws with it, named once, and
/// listed in that pass's `PassInfo` (so a reload compiles all of its variants).
#[test]
fn each_program_is_a_static_of_its_pass_and_listed_there() {
    let statics = shader_statics();
    assert!(statics.len() >= 15, "{statics:?}");
    let mut names: Vec<&String> = statics.iter().map(|(_, _, n)| n).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), statics.len(), "program names are unique");
    let files: Vec<(PathBuf, String)> = sources(&src())
        .into_iter()
        .map(|f| {
            let t = std::fs::read_to_string(&f).unwrap();
            (f, t)
        })
        .collect();
    for (file, ident, _) in &statics {
        let own = &files
            .iter()
            .find(|(f, _)| f.ends_with(format!("render/{file}")))
            .unwrap()
            .1;
        // Listed in the pass's PassInfo, so that every variant is compiled on a reload.
        let info = &own[own.find("const INFO: PassInfo").unwrap()..];
        let programs = &info[info.find("programs:").unwrap()..];
        let programs = &programs[..programs.find(']').unwrap()];
        assert!(
            programs.contains(&format!("&{ident}")),
            "render/{file}: {ident} is not in its PassInfo's programs"
        );
    }
}

fn shader_text(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("shaders")
            .join(name),
    )
    .unwrap()
}

#[test]
fn the_glsl_singletons_live_in_one_file_each() {
    // (what, where it may appear)
    let rules = [
        ("texelFetch(u_layer_", "gbuffer.glsl"),
        ("struct Light", "lights.glsl"),
        ("u_alpha_cutoff", "coverage.glsl"),
        ("struct Surface", "gbuffer.glsl"),
    ];
    for name in pbr_gl::render::Shaders::builtin().names() {
        let text = shader_text(name);
        for (what, home) in rules {
            if name != home {
                assert!(
                    !text.lines().any(|l| code(l).contains(what)),
                    "shaders/{name} has `{what}`: it lives in shaders/{home}"
                );
            }
        }
        // The layers are written through gbuffer.glsl's encode_ functions only.
        for l in text.lines().map(code) {
            let assigns = ["a", "b", "c"]
                .iter()
                .any(|x| l.contains(&format!("o_layer_{x} =")));
            assert!(
                !assigns || l.contains("encode_layer_"),
                "shaders/{name}: {l}"
            );
        }
    }
}

#[test]
fn gpu_light_is_laid_out_as_lights_glsl_declares_it() {
    let text = shader_text("lights.glsl");
    let body = &text[text.find("struct Light {").unwrap()..];
    let body = &body[..body.find("};").unwrap()];
    let mut size = 0;
    let mut fields = Vec::new();
    for line in body.lines().skip(1) {
        let mut words = code(line).split_whitespace();
        let (Some(ty), Some(name)) = (words.next(), words.next()) else {
            continue;
        };
        size += match ty {
            "vec4" | "ivec4" => 16,
            "mat4" => 64,
            other => panic!("lights.glsl: {other} in a std140 block: use vec4 and mat4"),
        };
        fields.push(name.trim_end_matches(';').to_string());
    }
    assert_eq!(
        std::mem::size_of::<pbr_gl::render::lighting::GpuLight>(),
        size,
        "GpuLight and lights.glsl's struct Light ({fields:?})"
    );
    let rust = std::fs::read_to_string(src().join("render/lighting.rs")).unwrap();
    let decl = &rust[rust.find("pub struct GpuLight {").unwrap()..];
    let decl = &decl[..decl.find("\n}").unwrap()];
    let rust_fields: Vec<String> = decl
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub "))
        .filter_map(|l| l.split_once(':').map(|(n, _)| n.to_string()))
        .filter(|n| !n.starts_with("struct"))
        .collect();
    assert_eq!(rust_fields, fields, "the same fields in the same order");
}

/// The bloom commit's files, as docs/adding-a-pass.md lists them, are the files git says it
/// touched (skipped, saying so, outside a git checkout or in a shallow one without it).
#[test]
fn the_bloom_commits_files_are_the_ones_the_guide_lists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/adding-a-pass.md")).unwrap();
    let fence = "```text files-of-the-bloom-commit\n";
    let listed = &doc[doc.find(fence).expect("the guide lists the files") + fence.len()..];
    let mut listed: Vec<&str> = listed[..listed.find("```").unwrap()].lines().collect();
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(root)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let Some(log) = git(&["log", "--format=%H %s"]) else {
        eprintln!("skipped: not a git checkout (git log failed)");
        return;
    };
    let Some(commit) = log
        .lines()
        .find(|l| {
            l.split_once(' ')
                .is_some_and(|(_, s)| s.starts_with("Bloom:"))
        })
        .map(|l| l[..40].to_string())
    else {
        eprintln!("skipped: the bloom commit is not in this (shallow?) history");
        return;
    };
    let touched = git(&["show", "--name-only", "--format=", &commit]).unwrap();
    let mut touched: Vec<&str> = touched.lines().filter(|l| !l.is_empty()).collect();
    listed.sort();
    touched.sort();
    assert_eq!(listed, touched, "docs/adding-a-pass.md against {commit}");
}
