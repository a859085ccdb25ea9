//! Which glTF extensions pbr-gl reads, and what it says about the others: a required one it
//! cannot read is an error naming it, an optional one a warning (the file renders without it).

use super::Ctx;
use crate::error::{Error, Result};

/// The extensions pbr-gl reads (docs/gltf.md says how far).
pub const SUPPORTED: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_texture_transform",
    "KHR_materials_emissive_strength",
    "KHR_mesh_quantization",
];

/// Checks the extension lists, and what the gltf crate's validation would index unchecked.
/// KHR_mesh_quantization, read here but unknown to the gltf crate, is taken off the required
/// list before the crate validates.
pub fn check(ctx: &Ctx, root: &mut gltf::json::Root) -> Result<()> {
    for (i, ext) in root.extensions_required.iter().enumerate() {
        if !SUPPORTED.contains(&ext.as_str()) {
            return Err(Error::gltf(
                &ctx.name,
                format!("/extensionsRequired/{i}"),
                format!(
                    "requires the extension {ext}, which pbr-gl does not support (it reads {}); \
                     re-export the file without it",
                    SUPPORTED.join(", ")
                ),
            ));
        }
    }
    root.extensions_required
        .retain(|e| e != "KHR_mesh_quantization");
    for ext in &root.extensions_used {
        if !SUPPORTED.contains(&ext.as_str()) && !root.extensions_required.contains(ext) {
            log::warn!(
                "{}: uses the optional extension {ext}, which pbr-gl ignores; it renders without it",
                ctx.name.display()
            );
        }
    }
    // The crate's primitive validation indexes `accessors` by POSITION before checking it.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    let name = match semantic {
                        gltf::json::validation::Checked::Valid(s) => s.to_string(),
                        gltf::json::validation::Checked::Invalid => "?".into(),
                    };
                    return Err(Error::gltf(
                        &ctx.name,
                        format!("/meshes/{m}/primitives/{p}/attributes/{name}"),
                        format!(
                            "refers to accessor {} but the file has {}; fix the index",
                            index.value(),
                            root.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
