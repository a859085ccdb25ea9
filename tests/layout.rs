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

fn code(line: &str) -> &str {
    line.split("//").next().unwrap_or("")
}

#[test]
fn unsafe_lives_only_in_the_gl_wrappers_and_the_platform_layer() {
    let mut found = Vec::new();
    for f in sources(&src()) {
        let rel = f
            .strip_prefix(src())
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if rel.starts_with("gl/") || rel.starts_with("platform/") {
            continue;
        }
        for (i, line) in std::fs::read_to_string(&f).unwrap().lines().enumerate() {
            if code(line).contains("unsafe") {
                found.push(format!("src/{rel}:{}: {}", i + 1, line.trim()));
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
    for f in sources(&src()) {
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
