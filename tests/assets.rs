//! The default scene's files are the generator's output, byte for byte: on disk in
//! `assets/default/` and compiled into the library. Regenerate with `pbr-gl generate-assets`.

use std::path::Path;

#[test]
fn committed_and_built_in_assets_match_the_generator() {
    let generated = pbr_gl::assets::default_scene_files();
    let built_in = pbr_gl::scene::DEFAULT_SCENE_FILES;
    let names: Vec<&str> = generated.iter().map(|(n, _)| *n).collect();
    let built_in_names: Vec<&str> = built_in.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        names, built_in_names,
        "src/scene/builtin.rs must list exactly the generated files"
    );
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/default");
    let mut total = 0;
    for ((name, bytes), (_, embedded)) in generated.iter().zip(built_in) {
        let on_disk = std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            on_disk == *bytes,
            "assets/default/{name} differs from the generator: run `pbr-gl generate-assets`"
        );
        assert!(
            embedded == bytes,
            "{name}: the built-in copy is stale: rebuild"
        );
        total += bytes.len();
    }
    // No stray files in the folder either.
    let mut on_disk = Vec::new();
    for entry in walk(&dir) {
        on_disk.push(
            entry
                .strip_prefix(&dir)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/"),
        );
    }
    on_disk.sort();
    let mut expected: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(on_disk, expected);
    assert!(
        total < 5 * 1024 * 1024,
        "the default scene is {total} bytes, over 5 MiB"
    );
}

#[test]
fn textures_are_at_most_512_square() {
    for (name, bytes) in pbr_gl::scene::DEFAULT_SCENE_FILES {
        if name.ends_with(".png") {
            let img = image::load_from_memory(bytes).unwrap();
            assert!(img.width() <= 512 && img.height() <= 512, "{name}");
        }
    }
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}
