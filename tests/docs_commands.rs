//! Every `pbr-gl render` and `pbr-gl figure` command written in the README and docs/ runs: the
//! commands in their ```sh blocks are extracted and run through the binary (smaller, with
//! outputs into a temporary folder). Commands that name a file of the user's (`model.glb`,
//! `my-scene.toml`), a shell variable or a placeholder are left out, and counted.

use std::path::{Path, PathBuf};
use std::process::Command;

fn markdown_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut dirs = vec![root.join("docs")];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "md") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// The command lines of the file's ```sh blocks: continuations joined, comments cut, `NAME=value`
/// variables substituted and `for v in a b c; do ... done` loops unrolled.
fn sh_commands(text: &str) -> Vec<String> {
    let (mut lines, mut inside, mut pending) = (Vec::new(), false, String::new());
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            inside = !inside && line.trim() == "```sh";
            continue;
        }
        if !inside {
            continue;
        }
        let line = line.split(" #").next().unwrap_or("").trim_end();
        if let Some(head) = line.strip_suffix('\\') {
            pending += head;
            continue;
        }
        lines.push(format!("{pending}{line}").trim().to_string());
        pending.clear();
    }
    let mut out: Vec<String> = Vec::new();
    let mut vars: Vec<(String, String)> = Vec::new();
    let mut pending_loop: Option<(String, Vec<String>)> = None;
    for line in lines {
        let mut line = line;
        for (name, value) in &vars {
            line = line.replace(&format!("${name}"), value);
        }
        if let Some(rest) = line.strip_prefix("for ") {
            let (var, values) = rest.split_once(" in ").unwrap_or(("", ""));
            let values = values
                .trim_end_matches("; do")
                .split_whitespace()
                .map(String::from)
                .collect();
            pending_loop = Some((var.to_string(), values));
            continue;
        }
        if line == "done" {
            pending_loop = None;
            continue;
        }
        if let Some((var, values)) = &pending_loop {
            out.extend(values.iter().map(|v| line.replace(&format!("${var}"), v)));
            continue;
        }
        match line.split_once('=') {
            Some((name, value))
                if !name.is_empty() && name.chars().all(|c| c.is_ascii_uppercase()) =>
            {
                vars.push((name.to_string(), value.to_string()));
            }
            _ => out.push(line),
        }
    }
    out
}

#[test]
fn every_render_and_figure_command_in_the_docs_runs() {
    let dir = tempfile::tempdir().unwrap();
    let (mut ran, mut skipped) = (0, Vec::new());
    for file in markdown_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for cmd in sh_commands(&text) {
            let words: Vec<&str> = cmd.split_whitespace().collect();
            let args: Vec<&str> = match words.as_slice() {
                ["pbr-gl", rest @ ..] => rest.to_vec(),
                ["cargo", "run", "--release", "--", rest @ ..] => rest.to_vec(),
                _ => continue,
            };
            if !matches!(args.first(), Some(&"render") | Some(&"figure")) {
                continue;
            }
            let user_file = |a: &str| {
                [".toml", ".gltf", ".glb", ".hdr", ".exr"]
                    .iter()
                    .any(|x| a.ends_with(x))
                    && !Path::new(env!("CARGO_MANIFEST_DIR")).join(a).exists()
            };
            if cmd.contains('$') || cmd.contains('[') || args.iter().any(|a| user_file(a)) {
                skipped.push(format!("{}: {cmd}", file.display()));
                continue;
            }
            // Outputs into the temporary folder; every image small.
            let mut run: Vec<String> = Vec::new();
            let mut it = args.iter();
            while let Some(a) = it.next() {
                match *a {
                    "-o" | "--output" | "--hdr" | "--dump-passes" => {
                        let target = it.next().expect("a value after an output flag");
                        let name = Path::new(target).file_name().unwrap().to_string_lossy();
                        run.push(a.to_string());
                        run.push(
                            dir.path()
                                .join(format!("{ran}-{name}"))
                                .display()
                                .to_string(),
                        );
                    }
                    "--width" | "--height" => {
                        it.next();
                    }
                    other => run.push(other.to_string()),
                }
            }
            if run[0] == "render" {
                run.extend(["--width", "48", "--height", "48"].map(String::from));
            }
            let o = Command::new(env!("CARGO_BIN_EXE_pbr-gl"))
                .args(&run)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "{}: `{cmd}` failed:\n{}",
                file.display(),
                String::from_utf8_lossy(&o.stderr)
            );
            ran += 1;
        }
    }
    eprintln!("{ran} commands ran; left out (user files, variables, placeholders):");
    for s in &skipped {
        eprintln!("  {s}");
    }
    assert!(ran >= 30, "only {ran} commands found");
}
