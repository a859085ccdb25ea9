//! Replays the fuzzing seeds and every input a fuzzer found (fuzz/seeds/TARGET/) through the
//! same entry points the cargo-fuzz targets call (src/fuzzing.rs), on stable Rust: none may
//! panic. The seeds that are valid inputs must also be accepted, so the entry points are known
//! to reach past the first error.

use std::path::Path;

fn replay(target: &str, run: fn(&[u8]) -> bool) -> (usize, usize) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/seeds")
        .join(target);
    let (mut n, mut accepted) = (0, 0);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for f in files {
        let bytes = std::fs::read(&f).unwrap();
        let ok = std::panic::catch_unwind(|| run(&bytes))
            .unwrap_or_else(|_| panic!("{target}: {} panicked", f.display()));
        n += 1;
        accepted += ok as usize;
    }
    assert!(n > 0, "no seeds for {target}");
    (n, accepted)
}

#[test]
fn every_seed_and_found_input_replays_without_a_panic() {
    use pbr_gl::fuzzing::*;
    for (target, run, min_accepted) in [
        ("scene_file", scene_file as fn(&[u8]) -> bool, 1),
        ("obj", obj, 2),
        ("png", png, 3),
        ("bundle", bundle, 1),
        ("gltf", gltf, 2),
        ("gltf_structured", gltf_structured, 3),
    ] {
        let (n, accepted) = replay(target, run);
        println!("{target}: {n} inputs, {accepted} accepted");
        assert!(
            accepted >= min_accepted,
            "{target}: only {accepted} of {n} accepted"
        );
    }
}
