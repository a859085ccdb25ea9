//! glTF metallic-roughness materials as pbr-gl materials: each texture becomes a map (the
//! channel glTF packs it in taken out on the CPU), each factor a [`Factors`] entry applied at
//! upload, so the shaders stay the paper's.

use super::Ctx;
use crate::error::Result;
use crate::scene::{
    AlphaMask, Channels, ColorMap, Factors, ImageData, Material, Sampling, ScalarMap, Wrap,
};
use std::collections::HashMap;

/// Which texture coordinates a primitive's maps read, and how they are transformed: one set
/// per material (pbr-gl's meshes carry one), taken from the first texture in the order base
/// colour, metallic-roughness, normal, occlusion, emissive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvChoice {
    /// TEXCOORD_n.
    pub set: u32,
    /// KHR_texture_transform as a 2x3 affine matrix (columns), or `None`.
    pub transform: Option<[[f32; 2]; 3]>,
}

/// Decoded images: each file decoded once (ahead, on every core, by [`Images::prefetch`]),
/// each (image, channels) selection made once and shared by every material that uses it.
#[derive(Default)]
pub struct Images {
    files: HashMap<usize, image::DynamicImage>,
    decoded: HashMap<(usize, u8), ImageData>,
}

fn channel_key(c: Channels) -> u8 {
    match c {
        Channels::Rgb => 10,
        Channels::First => 0,
        Channels::Nth(n) => n,
    }
}

fn sampling(sampler: gltf::texture::Sampler) -> Sampling {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
    };
    let (min_linear, min_mipmaps) = match sampler.min_filter() {
        None | Some(MinFilter::LinearMipmapLinear) => (true, Some(true)),
        Some(MinFilter::Nearest) => (false, None),
        Some(MinFilter::Linear) => (true, None),
        Some(MinFilter::NearestMipmapNearest) => (false, Some(false)),
        Some(MinFilter::LinearMipmapNearest) => (true, Some(false)),
        Some(MinFilter::NearestMipmapLinear) => (false, Some(true)),
    };
    Sampling {
        wrap_u: wrap(sampler.wrap_s()),
        wrap_v: wrap(sampler.wrap_t()),
        mag_linear: sampler.mag_filter() != Some(MagFilter::Nearest),
        min_mipmaps,
        min_linear,
    }
}

/// The name an image goes by in messages: its file, or the glTF file's `images/N`.
fn image_name(ctx: &Ctx, image: &gltf::Image) -> std::path::PathBuf {
    match image.source() {
        gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
            ctx.src.show(&ctx.beside(uri))
        }
        _ => ctx.name.join(format!("images/{}", image.index())),
    }
}

impl Images {
    /// The maps loaded so far, named, with their costs.
    fn loaded(&self) -> Vec<(String, u64)> {
        self.decoded
            .values()
            .map(|i| {
                (
                    i.name.display().to_string(),
                    crate::scene::budget::map_cost(i),
                )
            })
            .collect()
    }

    /// Decodes every image a material of `doc` uses, on every core. Best effort: an image that
    /// cannot be read, would pass the budget or does not decode is left to [`Images::get`],
    /// which reports it with its JSON pointer.
    pub fn prefetch(&mut self, ctx: &Ctx, buffers: &[Vec<u8>], doc: &gltf::Document) {
        let mut wanted: Vec<gltf::Image> = Vec::new();
        for m in doc.materials() {
            let pbr = m.pbr_metallic_roughness();
            let textures = [
                pbr.base_color_texture().map(|t| t.texture()),
                pbr.metallic_roughness_texture().map(|t| t.texture()),
                m.normal_texture().map(|t| t.texture()),
                m.occlusion_texture().map(|t| t.texture()),
                m.emissive_texture().map(|t| t.texture()),
            ];
            for t in textures.into_iter().flatten() {
                let image = t.source();
                if !wanted.iter().any(|w| w.index() == image.index())
                    && !self.files.contains_key(&image.index())
                {
                    wanted.push(image);
                }
            }
        }
        let mut costs = self.loaded();
        let mut jobs = Vec::new();
        for image in wanted {
            let Ok(bytes) = super::container::image_bytes(ctx, buffers, &image) else {
                continue;
            };
            let Some((w, h, sixteen)) = ImageData::peek(&bytes) else {
                continue;
            };
            let name = format!("{} ({w}x{h})", image_name(ctx, &image).display());
            let cost = crate::scene::budget::image_cost(w, h, true, sixteen);
            if crate::scene::budget::check(costs.clone(), Some((name.clone(), cost))).is_err() {
                break;
            }
            costs.push((name, cost));
            jobs.push((image.index(), image_name(ctx, &image), bytes));
        }
        use image::ImageFormat::{Jpeg, Png};
        let decoded = crate::input::parallel_map(&jobs, |(_, name, bytes)| {
            crate::scene::image::decode_file(name, bytes, &[Png, Jpeg]).ok()
        });
        for ((index, _, _), img) in jobs.iter().zip(decoded) {
            if let Some(img) = img {
                self.files.insert(*index, img);
            }
        }
    }

    /// The texture's image, `channels` of it, with the texture's sampler.
    fn get(
        &mut self,
        ctx: &Ctx,
        buffers: &[Vec<u8>],
        texture: gltf::Texture,
        channels: Channels,
    ) -> Result<ImageData> {
        let image = texture.source();
        let key = (image.index(), channel_key(channels));
        if !self.decoded.contains_key(&key) {
            let name = image_name(ctx, &image);
            let name = match channels {
                Channels::Nth(n @ 1..=3) => {
                    let channel = ["red", "green", "blue", "alpha"][n as usize];
                    std::path::PathBuf::from(format!("{} ({channel})", name.display()))
                }
                _ => name,
            };
            let budget = |w: u32, h: u32, sixteen: bool| {
                let rgb = channels == Channels::Rgb;
                let cost = crate::scene::budget::image_cost(w, h, rgb, sixteen);
                let what = format!("{} ({w}x{h})", name.display());
                crate::scene::budget::check(self.loaded(), Some((what, cost))).map_err(|m| {
                    crate::Error::gltf(
                        &ctx.name,
                        format!("/images/{}", image.index()),
                        format!("the scene {m}"),
                    )
                })
            };
            let selected = match self.files.get(&image.index()) {
                Some(file) => {
                    let sixteen = file.color().bytes_per_pixel() > file.color().channel_count();
                    budget(file.width(), file.height(), sixteen)?;
                    ImageData::select(name, file, channels)
                }
                None => {
                    let bytes = super::container::image_bytes(ctx, buffers, &image)?;
                    // The budget, from the header, before decoding: a small file may declare
                    // a huge image.
                    if let Some((w, h, sixteen)) = ImageData::peek(&bytes) {
                        budget(w, h, sixteen)?;
                    }
                    ImageData::decode_png_or_jpeg(name, &bytes, channels)?
                }
            };
            self.decoded.insert(key, selected);
        }
        let mut img = self.decoded[&key].clone();
        img.sampling = sampling(texture.sampler());
        Ok(img)
    }
}

/// The largest offset or scale (times the rotation) a KHR_texture_transform may give.
const MAX_TRANSFORM: f32 = 1e4;
/// The largest KHR_materials_emissive_strength: a luminance of 10⁴ cd/m² for a white
/// emissive texel, far under the half floats' 65504.
const MAX_EMISSIVE_STRENGTH: f32 = 1e4;

/// "TEXCOORD_1 through a KHR_texture_transform", for messages.
fn describe_uv(uv: &UvChoice) -> String {
    match uv.transform {
        Some(_) => format!("TEXCOORD_{} through a KHR_texture_transform", uv.set),
        None => format!("TEXCOORD_{}", uv.set),
    }
}

/// The material's factors, in the ranges glTF gives them (each error names its JSON pointer):
/// colours, metalness, roughness and occlusion strength in 0..1, an emissive strength in
/// 0..=10⁴, a normal scale within ±100, an alpha cutoff ≥ 0.
fn check_factors(ctx: &Ctx, m: &gltf::Material, at: &str) -> Result<()> {
    let bad = |key: &str, v: f32, range: &str| -> Result<()> {
        Err(crate::Error::gltf(
            &ctx.name,
            format!("{at}/{key}"),
            format!("is {v}; glTF gives it in {range}: fix the material"),
        ))
    };
    let unit = |v: &f32| (0.0..=1.0).contains(v);
    let pbr = m.pbr_metallic_roughness();
    if let Some(v) = pbr.base_color_factor().iter().find(|v| !unit(v)) {
        return bad("pbrMetallicRoughness/baseColorFactor", *v, "0..1");
    }
    for (key, v) in [
        ("pbrMetallicRoughness/metallicFactor", pbr.metallic_factor()),
        (
            "pbrMetallicRoughness/roughnessFactor",
            pbr.roughness_factor(),
        ),
    ] {
        if !unit(&v) {
            return bad(key, v, "0..1");
        }
    }
    if let Some(v) = m.emissive_factor().iter().find(|v| !unit(v)) {
        return bad("emissiveFactor", *v, "0..1");
    }
    if let Some(v) = m.emissive_strength() {
        if !(0.0..=MAX_EMISSIVE_STRENGTH).contains(&v) {
            return bad(
                "extensions/KHR_materials_emissive_strength/emissiveStrength",
                v,
                "0..=10000 here (a luminance of 10⁴ cd/m² at the most)",
            );
        }
    }
    if let Some(n) = m.normal_texture() {
        if !(-100.0..=100.0).contains(&n.scale()) {
            return bad("normalTexture/scale", n.scale(), "±100 here");
        }
    }
    if let Some(o) = m.occlusion_texture() {
        if !unit(&o.strength()) {
            return bad("occlusionTexture/strength", o.strength(), "0..1");
        }
    }
    if let Some(c) = m.alpha_cutoff() {
        if !(c >= 0.0 && c.is_finite()) {
            return bad("alphaCutoff", c, "numbers ≥ 0");
        }
    }
    Ok(())
}

/// A texture reference: its texture, texCoord set and transform.
struct Ref<'a> {
    texture: gltf::Texture<'a>,
    uv: UvChoice,
}

/// uv' = T · R · S · uv (KHR_texture_transform), as three columns of a 2x3 matrix. R turns
/// the coordinates counter-clockwise in glTF's u-right, v-down space, `[[c, s], [−s, c]]` by
/// rows: the transpose of the GLSL listing in the extension's README, which is known to be
/// wrong (KhronosGroup/glTF issue 1563); three.js, Babylon.js, Blender and the Khronos Sample
/// Viewer all rotate this way.
fn affine([ox, oy]: [f32; 2], rotation: f32, [sx, sy]: [f32; 2]) -> [[f32; 2]; 3] {
    let (s, c) = rotation.sin_cos();
    [[c * sx, -s * sx], [s * sy, c * sy], [ox, oy]]
}

/// `None` for the identity (a transform that changes nothing is no transform).
fn non_identity(m: [[f32; 2]; 3]) -> Option<[[f32; 2]; 3]> {
    (m != [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]).then_some(m)
}

/// A KHR_texture_transform given as JSON (on normal and occlusion textures).
fn json_transform(tex_coord: u32, ext: Option<&gltf::json::Value>) -> UvChoice {
    let Some(ext) = ext else {
        return UvChoice {
            set: tex_coord,
            transform: None,
        };
    };
    let pair = |key: &str, default: f32| -> [f32; 2] {
        let v = ext.get(key).and_then(|v| v.as_array());
        let at = |i: usize| {
            v.and_then(|a| a.get(i))
                .and_then(|x| x.as_f64())
                .map_or(default, |x| x as f32)
        };
        [at(0), at(1)]
    };
    let rotation = ext.get("rotation").and_then(|r| r.as_f64()).unwrap_or(0.0) as f32;
    UvChoice {
        set: ext
            .get("texCoord")
            .and_then(|t| t.as_u64())
            .map_or(tex_coord, |t| t as u32),
        transform: non_identity(affine(pair("offset", 0.0), rotation, pair("scale", 1.0))),
    }
}

fn info_ref<'a>(info: &gltf::texture::Info<'a>) -> Ref<'a> {
    let transform = info.texture_transform();
    let set = transform
        .as_ref()
        .and_then(|t| t.tex_coord())
        .unwrap_or(info.tex_coord());
    let transform =
        transform.and_then(|t| non_identity(affine(t.offset(), t.rotation(), t.scale())));
    Ref {
        texture: info.texture(),
        uv: UvChoice { set, transform },
    }
}

/// The material of a primitive (`None`: glTF's default material), and its texture coordinates.
pub fn convert(
    ctx: &Ctx,
    buffers: &[Vec<u8>],
    images: &mut Images,
    m: &gltf::Material,
) -> Result<(Material, UvChoice)> {
    let at = m.index().map_or("the default material".to_string(), |i| {
        format!("/materials/{i}")
    });
    check_factors(ctx, m, &at)?;
    let pbr = m.pbr_metallic_roughness();
    let base = pbr.base_color_texture().map(|i| info_ref(&i));
    let mr = pbr.metallic_roughness_texture().map(|i| info_ref(&i));
    // The gltf crate reads KHR_texture_transform on textureInfo only: on normal and
    // occlusion textures it is read here from the extension's JSON.
    let normal = m.normal_texture().map(|n| Ref {
        texture: n.texture(),
        uv: json_transform(n.tex_coord(), n.extension_value("KHR_texture_transform")),
    });
    let occlusion = m.occlusion_texture().map(|o| Ref {
        texture: o.texture(),
        uv: json_transform(o.tex_coord(), o.extension_value("KHR_texture_transform")),
    });
    let emissive = m.emissive_texture().map(|i| info_ref(&i));
    let refs = [&base, &mr, &normal, &occlusion, &emissive];
    let uv = refs
        .iter()
        .find_map(|r| r.as_ref().map(|r| r.uv))
        .unwrap_or(UvChoice {
            set: 0,
            transform: None,
        });
    for (r, slot) in refs.iter().zip([
        "pbrMetallicRoughness/baseColorTexture",
        "pbrMetallicRoughness/metallicRoughnessTexture",
        "normalTexture",
        "occlusionTexture",
        "emissiveTexture",
    ]) {
        if let Some(r) = r {
            if let Some(t) = r.uv.transform {
                if !t.iter().flatten().all(|v| v.abs() <= MAX_TRANSFORM) {
                    return Err(crate::Error::gltf(
                        &ctx.name,
                        format!("{at}/{slot}/extensions/KHR_texture_transform"),
                        format!(
                            "scales or offsets the texture coordinates by more than {MAX_TRANSFORM} (its matrix {t:?}); give an offset and a scale within ±{MAX_TRANSFORM}"
                        ),
                    ));
                }
            }
            if r.uv != uv {
                log::warn!(
                    "{}: {at}/{slot}: reads {} while the material's first texture reads {}; pbr-gl's meshes carry one set of texture coordinates, so it reads the first's",
                    ctx.name.display(),
                    describe_uv(&r.uv),
                    describe_uv(&uv)
                );
            }
        }
    }
    let mut tex = |r: &Option<Ref>, channels| -> Result<Option<ImageData>> {
        r.as_ref()
            .map(|r| images.get(ctx, buffers, r.texture.clone(), channels))
            .transpose()
    };
    let [br, bg, bb, ba] = pbr.base_color_factor();
    let strength = m.emissive_strength().unwrap_or(1.0);
    let ef = m.emissive_factor().map(|v| v * strength);
    let scalar = |img: Option<ImageData>| img.map_or(ScalarMap::Constant(1.0), ScalarMap::Image);
    let mut material = Material {
        albedo: tex(&base, Channels::Rgb)?.map_or(ColorMap::Constant([1.0; 3]), ColorMap::Image),
        normal: tex(&normal, Channels::Rgb)?,
        metalness: scalar(tex(&mr, Channels::Nth(2))?),
        roughness: scalar(tex(&mr, Channels::Nth(1))?),
        occlusion: scalar(tex(&occlusion, Channels::First)?),
        emissive: tex(&emissive, Channels::Rgb)?
            .map_or(ColorMap::Constant([1.0; 3]), ColorMap::Image),
        factors: Factors {
            albedo: [br, bg, bb],
            metalness: pbr.metallic_factor(),
            roughness: pbr.roughness_factor(),
            normal_scale: m.normal_texture().map_or(1.0, |n| n.scale()),
            occlusion_strength: m.occlusion_texture().map_or(1.0, |o| o.strength()),
            emissive: ef,
        },
        alpha: None,
        double_sided: m.double_sided(),
        ..Material::default()
    };
    material.alpha = alpha(
        ctx,
        buffers,
        images,
        m,
        &at,
        base.as_ref().map(|r| &r.texture),
        ba,
    )?;
    Ok((material, uv))
}

/// alphaMode MASK (and BLEND, drawn as MASK at 0.5): the base colour texture's alpha as the
/// coverage, the factor's alpha folded into the cutoff.
fn alpha(
    ctx: &Ctx,
    buffers: &[Vec<u8>],
    images: &mut Images,
    m: &gltf::Material,
    at: &str,
    base: Option<&gltf::Texture>,
    factor_alpha: f32,
) -> Result<Option<AlphaMask>> {
    let cutoff = match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => return Ok(None),
        gltf::material::AlphaMode::Mask => m.alpha_cutoff().unwrap_or(0.5),
        gltf::material::AlphaMode::Blend => {
            log::warn!(
                "{}: {at}: alphaMode BLEND is drawn as MASK with cutoff 0.5 (deferred shading cannot blend; see docs/gltf.md)",
                ctx.name.display()
            );
            0.5
        }
    };
    let coverage = base
        .map(|t| images.get(ctx, buffers, t.clone(), Channels::Nth(3)))
        .transpose()?
        .map_or(ScalarMap::Constant(1.0), ScalarMap::Image);
    // coverage · factor < cutoff  ⇔  coverage < cutoff / factor.
    let cutoff = if factor_alpha > 0.0 {
        cutoff / factor_alpha
    } else {
        f32::INFINITY
    };
    Ok(Some(AlphaMask { coverage, cutoff }))
}
