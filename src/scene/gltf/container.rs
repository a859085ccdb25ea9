//! The outside of a glTF file: the GLB container, the JSON, its validation, and the bytes of
//! its buffers and images (GLB chunk, data URI or file beside it). Every size is checked before
//! anything is allocated by it; every error names the file and the JSON pointer of the culprit.

use super::Ctx;
use crate::error::{Error, Result};
use base64::Engine;

/// The largest .gltf / .glb / .bin file read, in bytes (as for OBJ files).
pub const MAX_GLTF_FILE_BYTES: u64 = 1 << 30;

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Splits a file into its JSON and, for a .glb, its binary chunk. A file not starting with the
/// GLB magic is taken as JSON.
pub fn split<'a>(ctx: &Ctx, bytes: &'a [u8]) -> Result<(&'a [u8], Option<&'a [u8]>)> {
    if !bytes.starts_with(GLB_MAGIC) {
        return Ok((bytes, None));
    }
    let bad = |m: String| {
        Error::gltf(
            &ctx.name,
            "",
            format!("{m}; the .glb is truncated or corrupt: re-export it"),
        )
    };
    let (Some(version), Some(length)) = (u32_at(bytes, 4), u32_at(bytes, 8)) else {
        return Err(bad("its 12-byte GLB header is cut short".into()));
    };
    if version != 2 {
        return Err(Error::gltf(
            &ctx.name,
            "",
            format!("is GLB version {version}; pbr-gl reads glTF 2.0 (GLB version 2): convert it"),
        ));
    }
    let length = length as usize;
    if length < 20 || length > bytes.len() {
        return Err(bad(format!(
            "its header gives a length of {length} bytes, the file has {}",
            bytes.len()
        )));
    }
    let bytes = &bytes[..length];
    let chunk = |at: usize, what: &str| -> Result<Option<(u32, &'a [u8])>> {
        if at == bytes.len() {
            return Ok(None);
        }
        let (Some(len), Some(ty)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
            return Err(bad(format!(
                "the {what} chunk's header at byte {at} is cut short"
            )));
        };
        let start = at + 8;
        match start
            .checked_add(len as usize)
            .filter(|&end| end <= bytes.len())
        {
            Some(end) => Ok(Some((ty, &bytes[start..end]))),
            None => Err(bad(format!(
                "the {what} chunk at byte {at} says it holds {len} bytes, only {} follow",
                bytes.len() - start
            ))),
        }
    };
    let Some((CHUNK_JSON, json)) = chunk(12, "JSON")? else {
        return Err(bad("its first chunk is not the JSON chunk".into()));
    };
    // Chunks are 4-byte aligned: the next starts after the padding.
    let next = (12 + 8 + json.len()).next_multiple_of(4).min(bytes.len());
    let bin = match chunk(next, "BIN")? {
        Some((CHUNK_BIN, bin)) => Some(bin),
        Some(_) | None => None, // unknown chunk types are to be ignored (glTF 2.0, 4.4.3)
    };
    Ok((json, bin))
}

/// `meshes[0].primitives[1].attributes["POSITION"]` (the gltf crate's path) as a JSON pointer,
/// `/meshes/0/primitives/1/attributes/POSITION`.
pub fn pointer(path: &str) -> String {
    let mut out = String::new();
    let mut chars = path.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '.' => out.push('/'),
            '[' => {
                out.push('/');
                let quoted = chars.peek() == Some(&'"');
                if quoted {
                    chars.next();
                }
                for c in chars.by_ref() {
                    if (quoted && c == '"') || (!quoted && c == ']') {
                        break;
                    }
                    out.push(c);
                }
                if quoted {
                    chars.next(); // the ']'
                }
            }
            c => {
                if out.is_empty() {
                    out.push('/');
                }
                out.push(c);
            }
        }
    }
    out
}

/// The gltf crate's paths spell extensions in camelCase; pointers spell them as the JSON does.
const EXTENSION_NAMES: &[(&str, &str)] = &[
    ("khrLightsPunctual", "KHR_lights_punctual"),
    ("khrTextureTransform", "KHR_texture_transform"),
    (
        "khrMaterialsEmissiveStrength",
        "KHR_materials_emissive_strength",
    ),
];

/// Parses and validates the JSON.
pub fn document(ctx: &Ctx, json: &[u8]) -> Result<gltf::Document> {
    let mut root: gltf::json::Root = gltf::json::deserialize::from_slice(json).map_err(|e| {
        Error::gltf(
            &ctx.name,
            "",
            format!("is not valid glTF JSON: {e}. Fix the JSON (or re-export the file)"),
        )
    })?;
    super::extensions::check(ctx, &mut root)?;
    gltf::Document::from_json(root).map_err(|e| match e {
        gltf::Error::Validation(errors) => {
            let (path, first) = &errors[0];
            let more = match errors.len() {
                1 => String::new(),
                n => format!(" (and {} more problems)", n - 1),
            };
            let mut at = pointer(&path.to_string());
            for (crate_name, json_name) in EXTENSION_NAMES {
                at = at.replace(crate_name, json_name);
            }
            Error::gltf(
                &ctx.name,
                at,
                format!("{first}{more}; the file breaks the glTF 2.0 schema: re-export it"),
            )
        }
        other => Error::gltf(&ctx.name, "", other.to_string()),
    })
}

/// The bytes of a `data:` URI, or `None` when `uri` is not one.
fn data_uri(ctx: &Ctx, uri: &str, at: &str, limit: u64) -> Option<Result<Vec<u8>>> {
    let rest = uri.strip_prefix("data:")?;
    let Some((head, payload)) = rest.split_once(',') else {
        return Some(Err(Error::gltf(
            &ctx.name,
            at,
            "its data URI has no ',' before the data",
        )));
    };
    if !head.ends_with(";base64") {
        return Some(Err(Error::gltf(
            &ctx.name,
            at,
            "its data URI is not base64 (`data:...;base64,...`), the only kind glTF uses",
        )));
    }
    if payload.len() as u64 / 4 * 3 > limit {
        return Some(Err(Error::gltf(
            &ctx.name,
            at,
            format!(
                "its data URI holds over {} MiB; the limit is {} MiB",
                payload.len() >> 20,
                limit >> 20
            ),
        )));
    }
    Some(
        base64::engine::general_purpose::STANDARD
            .decode(payload.trim_end())
            .map_err(|e| {
                Error::gltf(
                    &ctx.name,
                    at,
                    format!("its data URI is not valid base64 ({e}); re-export the file"),
                )
            }),
    )
}

/// `%20` and the like in a relative URI, decoded.
fn percent_decoded(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Why a (decoded) relative URI leaves the glTF file's folder, or `None` when it stays in it:
/// an absolute path, or more `..` than folders before them.
fn leaves_folder(uri: &str) -> Option<&'static str> {
    use std::path::Component;
    let mut depth = 0i64;
    for c in std::path::Path::new(uri).components() {
        match c {
            Component::Prefix(_) | Component::RootDir => return Some("is an absolute path"),
            Component::ParentDir => depth -= 1,
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
        }
        if depth < 0 {
            return Some("climbs out with `..`");
        }
    }
    None
}

/// The bytes a URI names: a data URI's, or a file's beside the glTF file.
pub fn uri_bytes(ctx: &Ctx, uri: &str, at: &str, what: &str) -> Result<Vec<u8>> {
    if let Some(bytes) = data_uri(ctx, uri, at, MAX_GLTF_FILE_BYTES) {
        return bytes;
    }
    if uri.contains("://") {
        return Err(Error::gltf(
            &ctx.name,
            at,
            format!("`{uri}` is a remote URL; pbr-gl reads local files only: download it beside the glTF file"),
        ));
    }
    let decoded = percent_decoded(uri);
    if let Some(why) = leaves_folder(&decoded).filter(|_| !super::outside_uris_allowed()) {
        return Err(Error::gltf(
            &ctx.name,
            at,
            format!(
                "`{uri}` {why}, outside the glTF file's folder; pbr-gl reads only the files in that \
                 folder and below, as a file from someone else could otherwise read any file: move \
                 the file beside the model, or allow it with --allow-outside-uris \
                 (`pbr_gl::scene::gltf::allow_outside_uris(true)` in code)"
            ),
        ));
    }
    let rel = ctx.beside(&decoded);
    ctx.src.read(&rel, MAX_GLTF_FILE_BYTES, what).map_err(|e| {
        Error::gltf(
            &ctx.name,
            at,
            format!(
                "cannot read {} ({e}); it must lie where the URI says, relative to the glTF file",
                ctx.src.show(&rel).display()
            ),
        )
    })
}

/// Every buffer's bytes, each at least as long as its `byteLength`.
pub fn buffers(ctx: &Ctx, doc: &gltf::Document, bin: Option<&[u8]>) -> Result<Vec<Vec<u8>>> {
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let at = format!("/buffers/{}", buffer.index());
        let bytes = match buffer.source() {
            gltf::buffer::Source::Bin => match bin {
                Some(b) => b.to_vec(),
                None => {
                    return Err(Error::gltf(
                        &ctx.name,
                        at,
                        "has no `uri`, so it is the GLB's binary chunk, but the file has none",
                    ))
                }
            },
            gltf::buffer::Source::Uri(uri) => uri_bytes(ctx, uri, &at, "a glTF buffer")?,
        };
        if bytes.len() < buffer.length() {
            return Err(Error::gltf(
                &ctx.name,
                at,
                format!(
                    "holds {} bytes but its byteLength is {}; the buffer is truncated: re-export the file",
                    bytes.len(),
                    buffer.length()
                ),
            ));
        }
        out.push(bytes);
    }
    Ok(out)
}

/// The bytes of a buffer view, checked to lie inside its buffer.
pub fn view_bytes<'b>(
    ctx: &Ctx,
    buffers: &'b [Vec<u8>],
    view: &gltf::buffer::View,
) -> Result<&'b [u8]> {
    let data = &buffers[view.buffer().index()];
    let end = view.offset().checked_add(view.length());
    match end.filter(|&e| e <= data.len()) {
        Some(end) => Ok(&data[view.offset()..end]),
        None => Err(Error::gltf(
            &ctx.name,
            format!("/bufferViews/{}", view.index()),
            format!(
                "reaches byte {} of buffer {}, which holds {} bytes; fix byteOffset / byteLength",
                view.offset() as u64 + view.length() as u64,
                view.buffer().index(),
                data.len()
            ),
        )),
    }
}

/// An image's encoded bytes.
pub fn image_bytes(ctx: &Ctx, buffers: &[Vec<u8>], image: &gltf::Image) -> Result<Vec<u8>> {
    let at = format!("/images/{}", image.index());
    match image.source() {
        gltf::image::Source::View { view, .. } => Ok(view_bytes(ctx, buffers, &view)?.to_vec()),
        gltf::image::Source::Uri { uri, .. } => uri_bytes(ctx, uri, &at, "an image"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_leaving_the_folder_are_told_apart() {
        for inside in [
            "a.bin",
            "textures/a.png",
            "./a.bin",
            "t/../a.png",
            "my%20model.bin",
        ] {
            assert_eq!(leaves_folder(inside), None, "{inside}");
        }
        for outside in ["../a.bin", "t/../../a.png", "/etc/passwd", "./../x"] {
            assert!(leaves_folder(outside).is_some(), "{outside}");
        }
        assert!(leaves_folder(&percent_decoded("%2e%2e/secret.bin")).is_some());
    }

    #[test]
    fn crate_paths_become_json_pointers() {
        assert_eq!(
            pointer("meshes[0].primitives[1].attributes[\"POSITION\"]"),
            "/meshes/0/primitives/1/attributes/POSITION"
        );
        assert_eq!(
            pointer("accessors[3].bufferView"),
            "/accessors/3/bufferView"
        );
        assert_eq!(pointer("scene"), "/scene");
    }

    #[test]
    fn percent_escapes_are_decoded() {
        assert_eq!(percent_decoded("my%20model.bin"), "my model.bin");
        assert_eq!(percent_decoded("100%"), "100%");
        assert_eq!(percent_decoded("a%2"), "a%2");
    }
}
