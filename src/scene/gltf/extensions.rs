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
    schema_rules(ctx, root)?;
    node_forest(ctx, root)?;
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

/// Rules of the glTF 2.0 specification the gltf crate's validation does not check: the major
/// version, a node's `matrix` given with TRS, accessor offsets aligned to their component.
fn schema_rules(ctx: &Ctx, root: &gltf::json::Root) -> Result<()> {
    let version = &root.asset.version;
    if version.split('.').next() != Some("2") {
        return Err(Error::gltf(
            &ctx.name,
            "/asset/version",
            format!(
                "says glTF {version:?}; pbr-gl reads glTF 2.0 (convert a glTF 1.0 file, e.g. with the Khronos glTF-Pipeline or Blender)"
            ),
        ));
    }
    for (i, node) in root.nodes.iter().enumerate() {
        if node.matrix.is_some()
            && (node.translation.is_some() || node.rotation.is_some() || node.scale.is_some())
        {
            return Err(Error::gltf(
                &ctx.name,
                format!("/nodes/{i}/matrix"),
                "is given together with translation, rotation or scale; glTF allows one or the other: keep one",
            ));
        }
    }
    for (i, a) in root.accessors.iter().enumerate() {
        let gltf::json::validation::Checked::Valid(ty) = &a.component_type else {
            continue;
        };
        let size = ty.0.size() as u64;
        let offset = a.byte_offset.map_or(0, |o| o.0);
        if offset % size != 0 {
            return Err(Error::gltf(
                &ctx.name,
                format!("/accessors/{i}/byteOffset"),
                format!(
                    "{offset} is not a multiple of its component's {size} bytes, as glTF requires; re-export the file"
                ),
            ));
        }
    }
    Ok(())
}

/// glTF's nodes form trees: no node is the child of two nodes (or listed twice by one), none is
/// its own ancestor, and a scene lists only roots, once each. Checked here, in one pass over
/// the parents, because the walk expands what it is given: a few dozen nodes listing the same
/// child twice would make an exponential walk.
fn node_forest(ctx: &Ctx, root: &gltf::json::Root) -> Result<()> {
    let n = root.nodes.len();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    for (i, node) in root.nodes.iter().enumerate() {
        for (k, child) in node.children.iter().flatten().enumerate() {
            let c = child.value();
            if c >= n {
                continue; // the crate's validation names it
            }
            if let Some(p) = parent[c] {
                let already = if p == i {
                    "which this node lists already".to_string()
                } else {
                    format!("which is already a child of node {p}")
                };
                return Err(Error::gltf(
                    &ctx.name,
                    format!("/nodes/{i}/children/{k}"),
                    format!(
                        "lists node {c}, {already}: glTF's nodes form trees, each with at most one parent; \
                         to show a mesh twice, give it a second node"
                    ),
                ));
            }
            parent[c] = Some(i);
        }
    }
    // A cycle: following the parents from some node comes back to it. Each node is walked up
    // once (0 unvisited, 1 on the current path, 2 done).
    let mut state = vec![0u8; n];
    for start in 0..n {
        let (mut at, mut path) = (Some(start), Vec::new());
        while let Some(i) = at.filter(|&i| state[i] == 0) {
            state[i] = 1;
            path.push(i);
            at = parent[i];
        }
        // Stopped on a node of this very path: the parents led back to it.
        if let Some(i) = at.filter(|&i| state[i] == 1) {
            return Err(Error::gltf(
                &ctx.name,
                format!("/nodes/{i}/children"),
                "makes the node its own ancestor (a cycle); glTF's nodes form trees",
            ));
        }
        for i in path {
            state[i] = 2;
        }
    }
    for (s, scene) in root.scenes.iter().enumerate() {
        let mut seen = std::collections::HashSet::new();
        for (k, node) in scene.nodes.iter().enumerate() {
            let v = node.value();
            if v >= n {
                continue;
            }
            if let Some(p) = parent[v] {
                return Err(Error::gltf(
                    &ctx.name,
                    format!("/scenes/{s}/nodes/{k}"),
                    format!("lists node {v}, a child of node {p}: a scene lists root nodes only"),
                ));
            }
            if !seen.insert(v) {
                return Err(Error::gltf(
                    &ctx.name,
                    format!("/scenes/{s}/nodes/{k}"),
                    format!("lists node {v} twice; list each root once"),
                ));
            }
        }
    }
    Ok(())
}
