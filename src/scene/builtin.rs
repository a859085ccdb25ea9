//! The default scene, compiled in. These files are written by `pbr-gl generate-assets`
//! (see `src/assets.rs`); a test checks that the generator still writes exactly these bytes.

macro_rules! files {
    ($($name:literal),* $(,)?) => {
        &[$(($name, include_bytes!(concat!("../../assets/default/", $name)) as &[u8])),*]
    };
}

/// (path relative to the scene file, contents) of every file of the default scene.
pub const DEFAULT_SCENE_FILES: &[(&str, &[u8])] = files![
    "scene.toml",
    "meshes/floor.obj",
    "meshes/sphere.obj",
    "meshes/cylinder.obj",
    "meshes/crate.obj",
    "meshes/torus.obj",
    "textures/floor_albedo.png",
    "textures/floor_normal.png",
    "textures/floor_roughness.png",
    "textures/copper_normal.png",
    "textures/copper_roughness.png",
    "textures/steel_normal.png",
    "textures/steel_roughness.png",
    "textures/wood_albedo.png",
    "textures/wood_normal.png",
    "textures/wood_roughness.png",
    "textures/painted_albedo.png",
    "textures/painted_metalness.png",
    "textures/painted_roughness.png",
    "textures/painted_normal.png",
    "textures/clay_normal.png",
];
