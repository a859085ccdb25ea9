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
    // Unchecked by the crate's validation, unwrapped by its API (found by fuzzing): an image
    // with neither a URI nor a buffer view, or a buffer view and no MIME type.
    for (i, image) in root.images.iter().enumerate() {
        let problem = match (&image.uri, &image.buffer_view, &image.mime_type) {
            (None, None, _) => Some("has neither `uri` nor `bufferView`: give one"),
            (Some(_), Some(_), _) => Some("has both `uri` and `bufferView`: give one"),
            (None, Some(_), None) => {
                Some("has a `bufferView` but no `mimeType` (glTF requires one)")
            }
            _ => None,
        };
        if let Some(problem) = problem {
            return Err(Error::gltf(&ctx.name, format!("/images/{i}"), problem));
        }
    }
    let lights = root
        .extensions
        .as_ref()
        .and_then(|e| e.khr_lights_punctual.as_ref())
        .map_or(0, |l| l.lights.len());
    for (i, node) in root.nodes.iter().enumerate() {
        let light = node
            .extensions
            .as_ref()
            .and_then(|e| e.khr_lights_punctual.as_ref());
        if let Some(l) = light {
            if l.light.value() >= lights {
                return Err(Error::gltf(
                    &ctx.name,
                    format!("/nodes/{i}/extensions/KHR_lights_punctual/light"),
                    format!(
                        "refers to light {} but the file defines {lights}",
                        l.light.value()
                    ),
                ));
            }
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
