//! A glTF mesh primitive as a pbr-gl mesh: attributes read through the checked accessor
//! reader, strips and fans turned into triangles, flat normals where the file has none (as the
//! glTF specification asks), texture coordinates transformed and turned to pbr-gl's convention
//! (v up), and tangents from the file or, failing that, MikkTSpace.

use super::accessor::{self, rows};
use super::material::UvChoice;
use super::Ctx;
use crate::error::{Error, Result};
use crate::scene::MeshData;
use gltf::mesh::{Mode, Semantic};

/// MikkTSpace over an indexed mesh; a vertex shared by faces whose tangents differ keeps the
/// last (as bevy's use of the same crate does).
struct Mikk<'a> {
    mesh: &'a mut MeshData,
}

impl bevy_mikktspace::Geometry for Mikk<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.indices.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.mesh.indices[face * 3 + vert] as usize]
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals[self.mesh.indices[face * 3 + vert] as usize]
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.mesh.uvs[self.mesh.indices[face * 3 + vert] as usize]
    }
    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        let i = self.mesh.indices[face * 3 + vert] as usize;
        self.mesh.tangents[i] = tangent;
    }
}

/// Replaces the mesh's tangents by MikkTSpace's, the tangent space glTF (and every baker)
/// specifies. Returns whether MikkTSpace could run (it cannot on meshes without UV area); the
/// mesh's own tangent frames stay where it could not.
pub fn mikktspace(mesh: &mut MeshData) -> bool {
    let before = mesh.tangents.clone();
    let ok = bevy_mikktspace::generate_tangents(&mut Mikk { mesh });
    let finite = mesh
        .tangents
        .iter()
        .all(|t| t.iter().all(|c| c.is_finite()));
    if !ok || !finite {
        mesh.tangents = before;
    }
    ok && finite
}

/// The triangles of `mode`'s index list.
fn triangles(mode: Mode, idx: Vec<u32>) -> Option<Vec<u32>> {
    match mode {
        Mode::Triangles => Some(idx),
        Mode::TriangleStrip => Some(
            (2..idx.len())
                .flat_map(|i| {
                    if i % 2 == 0 {
                        [idx[i - 2], idx[i - 1], idx[i]]
                    } else {
                        [idx[i - 1], idx[i - 2], idx[i]]
                    }
                })
                .collect(),
        ),
        Mode::TriangleFan => Some(
            (2..idx.len())
                .flat_map(|i| [idx[0], idx[i - 1], idx[i]])
                .collect(),
        ),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => None,
    }
}

/// Texture coordinates (after the transform) within ±[`MAX_UV`] and vertex colours in 0..1,
/// checked in glTF's terms, at their pointers, before the mesh's own checks (which speak OBJ).
fn check_uvs_and_colors(
    ctx: &Ctx,
    at: &str,
    set_name: &str,
    uv: UvChoice,
    uvs: Option<&[[f32; 2]]>,
    colors: Option<&[[f32; 4]]>,
) -> Result<()> {
    if let Some(t) = uvs
        .into_iter()
        .flatten()
        .find(|t| !t.iter().all(|c| c.abs() <= MAX_UV))
    {
        let transformed = uv.transform.is_some();
        return Err(Error::gltf(
            &ctx.name,
            format!("{at}/attributes/{set_name}"),
            format!(
                "gives a texture coordinate of {t:?}{}; coordinates past ±{MAX_UV} lose all precision: fix the coordinates{}",
                if transformed { " after the KHR_texture_transform" } else { "" },
                if transformed { " or the transform" } else { "" }
            ),
        ));
    }
    if let Some(c) = colors
        .into_iter()
        .flatten()
        .flat_map(|c| c.iter())
        .find(|c| !(0.0..=1.0).contains(*c))
    {
        return Err(Error::gltf(
            &ctx.name,
            format!("{at}/attributes/COLOR_0"),
            format!("holds {c}; glTF's vertex colours are in 0..1: fix the colours"),
        ));
    }
    Ok(())
}

/// The largest texture coordinate accepted, after the transform: f32 keeps a texel of a 4096²
/// map apart only below ~10³ repeats; past 10⁶ nothing is left.
const MAX_UV: f32 = 1e6;

/// Applies the texture transform and turns glTF's v (down) into pbr-gl's (up).
fn uv_to_pbr(uv: [f32; 2], t: Option<[[f32; 2]; 3]>) -> [f32; 2] {
    let [u, v] = match t {
        Some([c0, c1, c2]) => [
            c0[0] * uv[0] + c1[0] * uv[1] + c2[0],
            c0[1] * uv[0] + c1[1] * uv[1] + c2[1],
        ],
        None => uv,
    };
    [u, 1.0 - v]
}

/// The primitive's attribute `semantic` (named `name`) as rows, if it has it, checked to have
/// `n` elements.
#[allow(clippy::too_many_arguments)]
fn optional<const N: usize>(
    ctx: &Ctx,
    buffers: &[Vec<u8>],
    prim: &gltf::Primitive,
    at: &str,
    semantic: Semantic,
    name: &str,
    want: &accessor::Want,
    n: usize,
) -> Result<Option<Vec<[f32; N]>>> {
    let Some(a) = prim.get(&semantic) else {
        return Ok(None);
    };
    let at = format!("{at}/attributes/{name}");
    if a.count() != n {
        return Err(Error::gltf(
            &ctx.name,
            at,
            format!("has {} elements, POSITION has {n}; every attribute of a primitive has one per vertex", a.count()),
        ));
    }
    rows::<N>(ctx, buffers, &a, &at, want).map(Some)
}

/// The primitive as a mesh, or `None` (with a warning) for points and lines.
pub fn convert(
    ctx: &Ctx,
    buffers: &[Vec<u8>],
    prim: &gltf::Primitive,
    at: &str,
    uv: UvChoice,
    needs_tangents: bool,
) -> Result<Option<MeshData>> {
    let attr = |s: &Semantic| prim.get(s);
    let attr_at = |name: &str| format!("{at}/attributes/{name}");
    let Some(pos) = attr(&Semantic::Positions) else {
        return Err(Error::gltf(
            &ctx.name,
            attr_at("POSITION"),
            "is missing; every primitive needs positions",
        ));
    };
    let positions: Vec<[f32; 3]> = rows(
        ctx,
        buffers,
        &pos,
        &attr_at("POSITION"),
        &accessor::POSITION,
    )?;
    let n = positions.len();
    let Some(indices) = triangle_indices(ctx, buffers, prim, at, n)? else {
        return Ok(None);
    };
    let get =
        |semantic, name: &str, want| optional::<3>(ctx, buffers, prim, at, semantic, name, want, n);
    let normals = get(Semantic::Normals, "NORMAL", &accessor::NORMAL)?;
    let set_name = format!("TEXCOORD_{}", uv.set);
    let uvs = optional::<2>(
        ctx,
        buffers,
        prim,
        at,
        Semantic::TexCoords(uv.set),
        &set_name,
        &accessor::TEXCOORD,
        n,
    )?
    .map(|raw| {
        raw.into_iter()
            .map(|t| uv_to_pbr(t, uv.transform))
            .collect::<Vec<_>>()
    });
    let tangents = optional::<4>(
        ctx,
        buffers,
        prim,
        at,
        Semantic::Tangents,
        "TANGENT",
        &accessor::TANGENT,
        n,
    )?;
    let colors = optional::<4>(
        ctx,
        buffers,
        prim,
        at,
        Semantic::Colors(0),
        "COLOR_0",
        &accessor::COLOR,
        n,
    )?;
    check_uvs_and_colors(ctx, at, &set_name, uv, uvs.as_deref(), colors.as_deref())?;
    let name = ctx.name.join(at.trim_start_matches('/'));
    let mut mesh = build(&name, positions, normals, uvs, colors, indices)?;
    match tangents {
        Some(t) if mesh.tangents.len() == t.len() => {
            mesh.tangents = t
                .into_iter()
                .map(|[x, y, z, w]| [x, y, z, if w < 0.0 { -1.0 } else { 1.0 }])
                .collect()
        }
        _ if needs_tangents && mesh.has_uvs && !mikktspace(&mut mesh) => {
            log::warn!("{}: {at}: MikkTSpace found no tangent space (no UV area?); its normal map uses pbr-gl's own tangents", ctx.name.display());
        }
        _ => {}
    }
    Ok(Some(mesh))
}

/// The primitive's triangles as indices (its own, or 0..n), checked; `None` (with a
/// warning) for points and lines.
fn triangle_indices(
    ctx: &Ctx,
    buffers: &[Vec<u8>],
    prim: &gltf::Primitive,
    at: &str,
    n: usize,
) -> Result<Option<Vec<u32>>> {
    let indices = match prim.indices() {
        Some(a) => accessor::indices(ctx, buffers, &a, &format!("{at}/indices"), n)?,
        None => (0..n as u32).collect(),
    };
    let Some(indices) = triangles(prim.mode(), indices) else {
        log::warn!(
            "{}: {at}: mode {:?} draws points or lines; pbr-gl renders surfaces, so it is skipped",
            ctx.name.display(),
            prim.mode()
        );
        return Ok(None);
    };
    if indices.is_empty() || indices.len() % 3 != 0 {
        return Err(Error::gltf(
            &ctx.name,
            format!("{at}/indices"),
            format!(
                "gives {} indices, not a whole number of triangles",
                indices.len()
            ),
        ));
    }
    Ok(Some(indices))
}

/// The mesh, with the file's normals or, without them, flat ones.
fn build(
    name: &std::path::Path,
    positions: Vec<[f32; 3]>,
    normals: Option<Vec<[f32; 3]>>,
    uvs: Option<Vec<[f32; 2]>>,
    colors: Option<Vec<[f32; 4]>>,
    indices: Vec<u32>,
) -> Result<MeshData> {
    Ok(match normals {
        Some(normals) => {
            let mut mesh = MeshData::from_triangles(name, positions, Some(normals), uvs, indices)?;
            mesh.colors = colors.unwrap_or_default();
            mesh
        }
        None => {
            let mut mesh = flat(name, &positions, uvs.as_deref(), &indices)?;
            if let Some(c) = colors {
                mesh.colors = indices.iter().map(|&i| c[i as usize]).collect();
            }
            mesh
        }
    })
}

/// A mesh with flat normals: every triangle gets its own three vertices.
fn flat(
    name: &std::path::Path,
    positions: &[[f32; 3]],
    uvs: Option<&[[f32; 2]]>,
    indices: &[u32],
) -> Result<MeshData> {
    let p: Vec<[f32; 3]> = indices.iter().map(|&i| positions[i as usize]).collect();
    let mut normals = Vec::with_capacity(p.len());
    for f in p.chunks_exact(3) {
        let [a, b, c] = [f[0], f[1], f[2]].map(glam::Vec3::from_array);
        let nrm = (b - a)
            .cross(c - a)
            .try_normalize()
            .unwrap_or(glam::Vec3::Y)
            .to_array();
        normals.extend([nrm; 3]);
    }
    let uvs = uvs.map(|u| indices.iter().map(|&i| u[i as usize]).collect());
    let seq = (0..p.len() as u32).collect();
    MeshData::from_triangles(name, p, Some(normals), uvs, seq)
}
