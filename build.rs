//! Builds the list of the GLSL files under `shaders/` into the library, so that a new pass's
//! shader needs no list of its own: `render::Shaders::builtin()` holds every file there.

use std::fmt::Write as _;

fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("the shaders/ folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| {
            [".vert", ".frag", ".glsl"]
                .iter()
                .any(|ext| n.ends_with(ext))
        })
        .collect();
    names.sort();
    let mut out = String::from("&[\n");
    for n in &names {
        println!("cargo:rerun-if-changed={}", dir.join(n).display());
        writeln!(
            out,
            "    ({n:?}, include_str!({:?})),",
            dir.join(n).display().to_string()
        )
        .unwrap();
    }
    out.push_str("]\n");
    let dest = std::path::Path::new(&std::env::var("OUT_DIR").unwrap()).join("shaders.rs");
    std::fs::write(dest, out).expect("writing the shader list");
    source_hash();
}

/// `PBR_GL_SOURCE_HASH`: a hash of every file under `src/` (paths and contents), which the
/// disk cache's keys include (`src/cache.rs`), so that no build reads what other code cached.
fn source_hash() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    println!("cargo:rerun-if-changed={}", src.display());
    let mut files = Vec::new();
    let mut dirs = vec![src.clone()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("the src/ folder").flatten() {
            let path = entry.path();
            if path.is_dir() {
                dirs.push(path);
            } else {
                files.push(path);
            }
        }
    }
    files.sort();
    let mut h = xxhash_rust::xxh3::Xxh3::new();
    for f in &files {
        h.update(f.strip_prefix(&src).unwrap().to_string_lossy().as_bytes());
        h.update(&std::fs::read(f).expect("a source file"));
    }
    println!("cargo:rustc-env=PBR_GL_SOURCE_HASH={:032x}", h.digest128());
}
