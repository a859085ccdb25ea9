#![no_main]
// The structure-aware glTF target (src/fuzzing.rs: gltf_json builds a document from the
// bytes); tests/fuzz_corpus.rs replays its corpus on stable Rust.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = pbr_gl::fuzzing::gltf_structured(data);
});
