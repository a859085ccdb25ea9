#![no_main]
// See src/fuzzing.rs: tests/fuzz_corpus.rs replays this target's corpus on stable Rust.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = pbr_gl::fuzzing::gltf(data);
});
