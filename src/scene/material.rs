//! A surface's material: the paper's three maps (albedo, metalness, roughness) and the normal
//! and occlusion maps, each an image or a constant, with glTF's factors, alpha mask and
//! emission, and the Blinn-Phong parameters of the paper's comparison.

use super::ImageData;

/// An RGB map: an image, or one linear colour everywhere.
#[derive(Clone, Debug, PartialEq)]
pub enum ColorMap {
    /// A linear RGB value.
    Constant([f32; 3]),
    /// An image (albedo: sRGB-encoded; normal: linear, OpenGL +Y convention).
    Image(ImageData),
}

/// A one-channel map: an image, or one value everywhere.
#[derive(Clone, Debug, PartialEq)]
pub enum ScalarMap {
    /// A value in 0..=1.
    Constant(f32),
    /// An image; its first channel is used.
    Image(ImageData),
}

/// An object's four maps, as the metalness workflow of the paper defines them.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Base colour: the diffuse colour of a dielectric, the specular colour of a metal.
    pub albedo: ColorMap,
    /// Tangent-space normal map; `None` is flat.
    pub normal: Option<ImageData>,
    /// 0 dielectric … 1 metal.
    pub metalness: ScalarMap,
    /// Perceptual roughness 0 (mirror) … 1.
    pub roughness: ScalarMap,
    /// Ambient occlusion, 0 (closed) … 1 (open): scales the ambient term only, never the
    /// direct lights.
    pub occlusion: ScalarMap,
    /// Light the surface emits (glTF's emissive), linear RGB radiance, sRGB-encoded when an
    /// image: added to the luminance unshadowed. Black by default.
    pub emissive: ColorMap,
    /// Multipliers of the maps (glTF's factors), applied when the maps are uploaded.
    pub factors: Factors,
    /// Alpha testing (glTF's alphaMode MASK): texels whose coverage is below the cutoff are cut
    /// away in the G-buffer and the shadow passes. `None`: opaque.
    pub alpha: Option<AlphaMask>,
    /// Both faces are drawn (always for OBJ objects; glTF's `doubleSided`). `false`: back
    /// faces are culled.
    pub double_sided: bool,
    /// Blinn-Phong parameters for `shading = "phong"`, each given or (`None`) converted from
    /// the metalness-workflow maps as `brdf::phong_params` does.
    pub phong: Phong,
}

/// An object's own Blinn-Phong parameters (`[[object]] phong = { … }`), for the comparison
/// with the paper's PBR; each one left out is converted from the object's maps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Phong {
    /// Diffuse colour, linear RGB.
    pub diffuse: Option<[f32; 3]>,
    /// Specular colour, linear RGB.
    pub specular: Option<[f32; 3]>,
    /// Blinn-Phong exponent.
    pub shininess: Option<f32>,
}

/// Multipliers of a material's maps, glTF's factors. All one (and `normal_scale` 1) leaves the
/// maps as they are, which is what an OBJ object's material has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Factors {
    /// Albedo × this (glTF `baseColorFactor`, rgb; linear).
    pub albedo: [f32; 3],
    /// Metalness × this (`metallicFactor`).
    pub metalness: f32,
    /// Roughness × this (`roughnessFactor`).
    pub roughness: f32,
    /// The normal map's x and y × this, renormalised (`normalTexture.scale`).
    pub normal_scale: f32,
    /// Occlusion becomes `1 + strength · (occlusion − 1)` (`occlusionTexture.strength`).
    pub occlusion_strength: f32,
    /// Emissive × this (`emissiveFactor` × `KHR_materials_emissive_strength`).
    pub emissive: [f32; 3],
}

impl Default for Factors {
    fn default() -> Self {
        Factors {
            albedo: [1.0; 3],
            metalness: 1.0,
            roughness: 1.0,
            normal_scale: 1.0,
            occlusion_strength: 1.0,
            emissive: [1.0; 3],
        }
    }
}

/// Alpha testing: which texels are kept.
#[derive(Clone, Debug, PartialEq)]
pub struct AlphaMask {
    /// Coverage 0..1 (glTF: the base colour's alpha × `baseColorFactor.a`, folded into
    /// `cutoff`).
    pub coverage: ScalarMap,
    /// Texels with coverage below this are cut away.
    pub cutoff: f32,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            albedo: ColorMap::Constant([0.5, 0.5, 0.5]),
            normal: None,
            metalness: ScalarMap::Constant(0.0),
            roughness: ScalarMap::Constant(0.5),
            occlusion: ScalarMap::Constant(1.0),
            emissive: ColorMap::Constant([0.0; 3]),
            factors: Factors::default(),
            alpha: None,
            double_sided: true,
            phong: Phong::default(),
        }
    }
}

impl Material {
    /// The maps that are images: albedo, normal, metalness, roughness, occlusion, emissive and
    /// the alpha mask's coverage, in that order.
    pub fn images(&self) -> impl Iterator<Item = &ImageData> {
        fn color(c: &ColorMap) -> Option<&ImageData> {
            match c {
                ColorMap::Image(i) => Some(i),
                ColorMap::Constant(_) => None,
            }
        }
        fn scalar(c: &ScalarMap) -> Option<&ImageData> {
            match c {
                ScalarMap::Image(i) => Some(i),
                ScalarMap::Constant(_) => None,
            }
        }
        let mask = self.alpha.as_ref().and_then(|a| scalar(&a.coverage));
        [
            color(&self.albedo),
            self.normal.as_ref(),
            scalar(&self.metalness),
            scalar(&self.roughness),
            scalar(&self.occlusion),
            color(&self.emissive),
            mask,
        ]
        .into_iter()
        .flatten()
    }

    /// Whether any map is an image (and so needs texture coordinates on the mesh).
    pub fn uses_images(&self) -> bool {
        self.images().next().is_some()
    }

    /// Whether shading it samples an image: its albedo, metalness, roughness or occlusion is
    /// one, or it has a normal map (the emission and the coverage are read elsewhere).
    pub fn samples_maps(&self) -> bool {
        let image = |m: &ScalarMap| matches!(m, ScalarMap::Image(_));
        matches!(self.albedo, ColorMap::Image(_))
            || self.normal.is_some()
            || image(&self.metalness)
            || image(&self.roughness)
            || image(&self.occlusion)
    }

    /// Which of its scalar maps are images: 1 its metalness or roughness, 2 its occlusion
    /// (`GpuObject::scalar_maps`).
    pub fn scalar_maps(&self) -> u8 {
        let image = |m: &ScalarMap| matches!(m, ScalarMap::Image(_));
        u8::from(image(&self.metalness) || image(&self.roughness))
            | u8::from(image(&self.occlusion)) << 1
    }

    /// Whether the surface emits light at all.
    pub fn emits(&self) -> bool {
        let black = |c: [f32; 3]| c.iter().all(|&v| v <= 0.0);
        !black(self.factors.emissive)
            && match &self.emissive {
                ColorMap::Constant(c) => !black(*c),
                ColorMap::Image(_) => true,
            }
    }
}
