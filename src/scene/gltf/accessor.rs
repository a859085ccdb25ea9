//! Reading accessors, by hand rather than through the gltf crate's reader: every byte range is
//! checked (in u64, so nothing overflows) against the buffer that really holds the data before
//! anything is allocated, the component type is checked against what the attribute allows,
//! normalised integers (KHR_mesh_quantization) are decoded, and sparse substitution is applied.

use super::Ctx;
use crate::error::{Error, Result};
use gltf::accessor::{DataType, Dimensions};

/// Accessors without a buffer view (all zeros, perhaps sparse) may not claim more elements
/// than this, since nothing else bounds their size.
const MAX_UNBACKED: usize = 1 << 24;

/// What an attribute accepts.
pub struct Want {
    /// Its element type (VEC3 for POSITION, ...).
    pub dims: &'static [Dimensions],
    /// Accepted (component type, normalised) pairs.
    pub types: &'static [(DataType, bool)],
}

use DataType::{F32, I16, I8, U16, U32, U8};

/// POSITION, float or (KHR_mesh_quantization) any 8/16-bit integer.
pub const POSITION: Want = Want {
    dims: &[Dimensions::Vec3],
    types: &[
        (F32, false),
        (I8, false),
        (I8, true),
        (U8, false),
        (U8, true),
        (I16, false),
        (I16, true),
        (U16, false),
        (U16, true),
    ],
};
/// NORMAL.
pub const NORMAL: Want = Want {
    dims: &[Dimensions::Vec3],
    types: &[(F32, false), (I8, true), (I16, true)],
};
/// TANGENT.
pub const TANGENT: Want = Want {
    dims: &[Dimensions::Vec4],
    types: &[(F32, false), (I8, true), (I16, true)],
};
/// TEXCOORD_n.
pub const TEXCOORD: Want = Want {
    dims: &[Dimensions::Vec2],
    types: &[
        (F32, false),
        (U8, true),
        (U16, true),
        (I8, false),
        (I8, true),
        (U8, false),
        (I16, false),
        (I16, true),
        (U16, false),
    ],
};
/// COLOR_0.
pub const COLOR: Want = Want {
    dims: &[Dimensions::Vec3, Dimensions::Vec4],
    types: &[(F32, false), (U8, true), (U16, true)],
};
/// Indices.
pub const INDICES: Want = Want {
    dims: &[Dimensions::Scalar],
    types: &[(U8, false), (U16, false), (U32, false)],
};

fn name(t: DataType) -> &'static str {
    match t {
        I8 => "BYTE",
        U8 => "UNSIGNED_BYTE",
        I16 => "SHORT",
        U16 => "UNSIGNED_SHORT",
        U32 => "UNSIGNED_INT",
        F32 => "FLOAT",
    }
}

/// One component at `b`, decoded (normalised integers mapped to 0..1 or −1..1 as glTF says).
fn component(t: DataType, normalized: bool, b: &[u8]) -> f64 {
    let (v, max) = match t {
        I8 => (b[0] as i8 as f64, 127.0),
        U8 => (b[0] as f64, 255.0),
        I16 => (i16::from_le_bytes([b[0], b[1]]) as f64, 32767.0),
        U16 => (u16::from_le_bytes([b[0], b[1]]) as f64, 65535.0),
        U32 => (
            u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            4294967295.0,
        ),
        F32 => return f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
    };
    if normalized {
        (v / max).max(-1.0)
    } else {
        v
    }
}

/// `count` elements of `n` components each, read from `bytes` (the buffer view's bytes) at
/// `offset` with `stride` (0: tightly packed). The range is checked first.
#[allow(clippy::too_many_arguments)]
fn read_strided(
    ctx: &Ctx,
    at: &str,
    bytes: &[u8],
    offset: usize,
    stride: Option<usize>,
    count: usize,
    n: usize,
    t: DataType,
    normalized: bool,
) -> Result<Vec<f64>> {
    let size = t.size();
    let element = (n * size) as u64;
    let stride = stride.map_or(element, |s| s as u64);
    if stride < element {
        return Err(Error::gltf(
            &ctx.name,
            at,
            format!(
                "its buffer view's byteStride {stride} is less than the element's {element} bytes"
            ),
        ));
    }
    let end = if count == 0 {
        offset as u64
    } else {
        offset as u64 + stride * (count as u64 - 1) + element
    };
    if end > bytes.len() as u64 {
        return Err(Error::gltf(
            &ctx.name,
            at,
            format!(
                "{count} elements from byte {offset} need {end} bytes, its buffer view holds {}; \
                 the accessor is out of range: fix count / byteOffset",
                bytes.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(count * n);
    for i in 0..count {
        let start = offset + i * stride as usize;
        for c in 0..n {
            let b = &bytes[start + c * size..start + (c + 1) * size];
            out.push(component(t, normalized, b));
        }
    }
    Ok(out)
}

/// The accessor's elements as `n`-component rows of f64, checked against `want`.
pub fn read(
    ctx: &Ctx,
    buffers: &[Vec<u8>],
    accessor: &gltf::Accessor,
    at: &str,
    want: &Want,
) -> Result<(Vec<f64>, usize)> {
    let (t, dims, normalized) = (
        accessor.data_type(),
        accessor.dimensions(),
        accessor.normalized(),
    );
    let at_acc = format!("{at} (accessor {})", accessor.index());
    if !want.dims.contains(&dims) {
        let names: Vec<String> = want
            .dims
            .iter()
            .map(|d| format!("{d:?}").to_uppercase())
            .collect();
        return Err(Error::gltf(
            &ctx.name,
            at,
            format!(
                "accessor {} is {}, this attribute takes {}",
                accessor.index(),
                format!("{dims:?}").to_uppercase(),
                names.join(" or ")
            ),
        ));
    }
    if !want.types.contains(&(t, normalized)) {
        let norm = if normalized { "normalized " } else { "" };
        return Err(Error::gltf(
            &ctx.name,
            at,
            format!(
                "accessor {} has componentType {}{}, which this attribute does not allow (glTF 2.0 §3.7.2.1, KHR_mesh_quantization): re-export the file",
                accessor.index(),
                norm,
                name(t)
            ),
        ));
    }
    let n = dims.multiplicity();
    let count = accessor.count();
    let mut values = match accessor.view() {
        Some(view) => {
            let bytes = super::container::view_bytes(ctx, buffers, &view)?;
            read_strided(ctx, &at_acc, bytes, accessor.offset(), view.stride(), count, n, t, normalized)?
        }
        None if count <= MAX_UNBACKED => vec![0.0; count * n],
        None => {
            return Err(Error::gltf(
                &ctx.name,
                at,
                format!("accessor {} has no buffer view and claims {count} elements (the limit is {MAX_UNBACKED})", accessor.index()),
            ))
        }
    };
    if let Some(sparse) = accessor.sparse() {
        apply_sparse(ctx, buffers, accessor, &sparse, &mut values, n)?;
    }
    Ok((values, n))
}

/// Sparse substitution (glTF 2.0 §3.6.2.3): values replaced at the listed indices.
fn apply_sparse(
    ctx: &Ctx,
    buffers: &[Vec<u8>],
    accessor: &gltf::Accessor,
    sparse: &gltf::accessor::sparse::Sparse,
    values: &mut [f64],
    n: usize,
) -> Result<()> {
    let (t, normalized, count) = (
        accessor.data_type(),
        accessor.normalized(),
        accessor.count(),
    );
    let k = sparse.count();
    let sp_at = format!("/accessors/{}/sparse", accessor.index());
    let it = match sparse.indices().index_type() {
        gltf::accessor::sparse::IndexType::U8 => U8,
        gltf::accessor::sparse::IndexType::U16 => U16,
        gltf::accessor::sparse::IndexType::U32 => U32,
    };
    let iv = sparse.indices().view();
    let ib = super::container::view_bytes(ctx, buffers, &iv)?;
    let indices = read_strided(
        ctx,
        &format!("{sp_at}/indices"),
        ib,
        sparse.indices().offset(),
        None,
        k,
        1,
        it,
        false,
    )?;
    let vv = sparse.values().view();
    let vb = super::container::view_bytes(ctx, buffers, &vv)?;
    let subs = read_strided(
        ctx,
        &format!("{sp_at}/values"),
        vb,
        sparse.values().offset(),
        None,
        k,
        n,
        t,
        normalized,
    )?;
    for (j, &i) in indices.iter().enumerate() {
        let i = i as usize;
        if i >= count {
            return Err(Error::gltf(
                &ctx.name,
                format!("{sp_at}/indices"),
                format!("sparse index {i} is beyond the accessor's {count} elements"),
            ));
        }
        values[i * n..(i + 1) * n].copy_from_slice(&subs[j * n..(j + 1) * n]);
    }
    Ok(())
}

/// Rows of `N` f32 components; non-finite values are an error naming the attribute.
pub fn rows<const N: usize>(
    ctx: &Ctx,
    buffers: &[Vec<u8>],
    accessor: &gltf::Accessor,
    at: &str,
    want: &Want,
) -> Result<Vec<[f32; N]>> {
    let (values, n) = read(ctx, buffers, accessor, at, want)?;
    if values.iter().any(|v| !v.is_finite()) {
        return Err(Error::gltf(
            &ctx.name,
            at,
            "holds a value that is not a finite number (NaN or infinity)",
        ));
    }
    Ok(values
        .chunks_exact(n)
        .map(|c| std::array::from_fn(|k| c.get(k).copied().unwrap_or(1.0) as f32))
        .collect())
}

/// Indices, each checked against `vertices`.
pub fn indices(
    ctx: &Ctx,
    buffers: &[Vec<u8>],
    accessor: &gltf::Accessor,
    at: &str,
    vertices: usize,
) -> Result<Vec<u32>> {
    let (values, _) = read(ctx, buffers, accessor, at, &INDICES)?;
    let mut out = Vec::with_capacity(values.len());
    for v in values {
        if v as usize >= vertices {
            return Err(Error::gltf(
                &ctx.name,
                at,
                format!("index {v} is beyond the primitive's {vertices} vertices; fix the indices"),
            ));
        }
        out.push(v as u32);
    }
    Ok(out)
}
