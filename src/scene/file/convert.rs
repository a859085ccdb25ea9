//! The parsed file turned into the scene: `[render]` through the declared settings, objects
//! (OBJ or glTF) and their materials, lights, the environment.

use super::super::{
    Channels, ColorMap, Light, LightKind, Material, Object, OrbitRig, RenderSettings, Scene,
    SpotRamp, Transform, MAX_OBJECTS,
};
use super::assets::Ctx;
use super::schema::*;
use super::values::*;
use crate::error::{Error, Result};
use glam::Vec3;
use std::path::Path;
use toml::Spanned;

impl Ctx<'_> {
    /// `word` parsed by its type's `FromStr`, the error at its position.
    pub(super) fn word<T: std::str::FromStr<Err = String>>(
        &self,
        word: &Spanned<String>,
    ) -> Result<T> {
        word.get_ref()
            .parse()
            .map_err(|m| self.err_at(word.span(), m))
    }

    /// Applies `[render]`: every key a declared setting (or `look`), applied in the
    /// declarations' order, then the whole checked (a size and the supersampling are checked
    /// together, whichever comes first in the file), an error at the line of the key it is
    /// about.
    pub(super) fn render(&self, r: &RenderFile, s: &mut RenderSettings) -> Result<()> {
        use crate::scene::settings::declared::{all, setting, unknown, Given};
        for key in r.keys() {
            if key.get_ref() != "look" && setting(key.get_ref()).is_none() {
                return Err(self.err_at(key.span(), unknown(key.get_ref())));
            }
        }
        let given = |key: &str| r.iter().find(|(k, _)| k.get_ref() == key);
        let settings = all();
        for (i, declared) in settings.iter().enumerate() {
            let Some((key, value)) = given(declared.key) else {
                continue;
            };
            if let Some(other) = declared.conflicts.filter(|o| given(o).is_some()) {
                if settings[..i].iter().any(|s| s.key == other) {
                    return Err(self.err_at(
                        key.span(),
                        format!(
                            "`{other}` and `{}` both set the same: give one of them",
                            declared.key
                        ),
                    ));
                }
            }
            declared
                .set(s, Given::Toml(value.get_ref()))
                .map_err(|m| self.err_at(value.span(), format!("`{}` {m}", key.get_ref())))?;
        }
        let Err(crate::Error::Invalid { what, message }) = s.validate() else {
            return Ok(());
        };
        // The key the check names, or one it follows from (a size, for the supersampling).
        let about = crate::scene::settings::declared::key_of(what);
        let at = [about, "width", "height"]
            .iter()
            .find_map(|k| given(k).map(|(_, v)| v.span()));
        Err(match at {
            Some(span) => self.err_at(span, format!("`{about}` {message}")),
            None => self.whole_file(format!("[render]: `{about}` {message}")),
        })
    }

    /// Loads every `[[object]]`.
    pub(super) fn objects(&mut self, objects: &[ObjectFile], scene: &mut Scene) -> Result<()> {
        if objects.len() > MAX_OBJECTS {
            return Err(Error::Scene {
                path: self.name.to_path_buf(),
                line: 0,
                column: 0,
                message: format!(
                    "has {} objects; at most {MAX_OBJECTS} fit in the stencil buffer: merge some meshes",
                    objects.len(),
                ),
            });
        }
        for (i, o) in objects.iter().enumerate() {
            match (&o.mesh, &o.gltf) {
                (Some(mesh), None) => {
                    let object = self.object(i, o, mesh)?;
                    scene.objects.push(object);
                }
                (None, Some(gltf)) => self.gltf_object(o, gltf, scene)?,
                (Some(mesh), Some(_)) => {
                    return Err(self.err_at(
                        mesh.span(),
                        "give `mesh` (an OBJ file) or `gltf` (a glTF file), not both",
                    ))
                }
                (None, None) => {
                    return Err(self.whole_file(format!(
                        "[[object]] number {} has neither `mesh` (an OBJ file) nor `gltf` (a glTF file): give one",
                        i + 1
                    )))
                }
            }
        }
        if scene.objects.len() > crate::scene::MAX_SCENE_OBJECTS {
            return Err(self.whole_file(format!(
                "makes {} objects; at most {} fit in a scene",
                scene.objects.len(),
                crate::scene::MAX_SCENE_OBJECTS
            )));
        }
        Ok(())
    }

    /// A `gltf = "file"` object: the file's scene (or its node `node`), placed by the table's
    /// transform, its materials overridden by the table's map keys.
    pub(super) fn gltf_object(
        &mut self,
        o: &ObjectFile,
        rel: &Spanned<String>,
        scene: &mut Scene,
    ) -> Result<()> {
        let node = o.node.as_ref().map(|n| n.get_ref().as_str());
        let g = crate::scene::gltf::load_from(self.src, rel.get_ref(), node)
            .map_err(|e| self.err_at(rel.span(), e.to_string()))?;
        let mut overrides = Material::default();
        self.material(o, &mut overrides)?;
        let first = scene.objects.len();
        scene.add_gltf_scene(g, transform_of(o));
        for object in &mut scene.objects[first..] {
            let m = &mut object.material;
            if o.albedo.is_some() {
                (m.albedo, m.factors.albedo) = (overrides.albedo.clone(), [1.0; 3]);
            }
            if o.normal.is_some() {
                (m.normal, m.factors.normal_scale) = (overrides.normal.clone(), 1.0);
            }
            if o.metalness.is_some() {
                (m.metalness, m.factors.metalness) = (overrides.metalness.clone(), 1.0);
            }
            if o.roughness.is_some() {
                (m.roughness, m.factors.roughness) = (overrides.roughness.clone(), 1.0);
            }
            if o.occlusion.is_some() {
                (m.occlusion, m.factors.occlusion_strength) = (overrides.occlusion.clone(), 1.0);
            }
            if let Some(name) = &o.name {
                object.name = format!("{name}: {}", object.name);
            }
        }
        Ok(())
    }

    /// The table's map keys, onto `material`.
    pub(super) fn material(&mut self, o: &ObjectFile, material: &mut Material) -> Result<()> {
        if let Some(a) = &o.albedo {
            material.albedo = match a.get_ref() {
                MapValue::Rgb(c) if c.iter().all(|v| v.is_finite() && *v >= 0.0) => {
                    ColorMap::Constant(*c)
                }
                MapValue::Rgb(c) => {
                    return Err(self.err_at(
                        a.span(),
                        format!("`albedo` {c:?}: give finite values ≥ 0 (linear)"),
                    ))
                }
                MapValue::Path(p) => {
                    ColorMap::Image(self.image(&Spanned::new(a.span(), p.clone()), Channels::Rgb)?)
                }
                MapValue::Number(_) => {
                    return Err(
                        self.err_at(a.span(), "albedo is [r, g, b] (linear) or a path to a PNG")
                    )
                }
            };
        }
        if let Some(n) = &o.normal {
            material.normal = Some(self.image(n, Channels::Rgb)?);
        }
        for (value, slot, what) in [
            (&o.metalness, &mut material.metalness, "metalness"),
            (&o.roughness, &mut material.roughness, "roughness"),
            (&o.occlusion, &mut material.occlusion, "occlusion"),
        ] {
            if let Some(v) = value {
                *slot = self.scalar(v, what)?;
            }
        }
        if let Some(p) = &o.phong {
            if let Some(n) = &p.shininess {
                if n.get_ref().0 > 1e6 {
                    return Err(self.err_at(n.span(), "`shininess` is at most 1e6 (a mirror)"));
                }
            }
            material.phong = crate::scene::Phong {
                diffuse: p.diffuse.as_ref().map(|c| c.0.to_array()),
                specular: p.specular.as_ref().map(|c| c.0.to_array()),
                shininess: p.shininess.as_ref().map(|n| n.get_ref().0),
            };
        }
        Ok(())
    }

    pub(super) fn object(
        &mut self,
        i: usize,
        o: &ObjectFile,
        mesh_rel: &Spanned<String>,
    ) -> Result<Object> {
        if let Some(n) = &o.node {
            return Err(self.err_at(
                n.span(),
                "`node` picks a node of a `gltf` file; this object is an OBJ `mesh`",
            ));
        }
        let mut material = Material::default();
        self.material(o, &mut material)?;
        let mesh = self.mesh(mesh_rel)?;
        if material.uses_images() && !mesh.has_uvs {
            return Err(self.err_at(
                mesh_rel.span(),
                format!(
                    "{} lacks texture coordinates (`vt`) on some or all of its faces, so texture \
                     maps cannot be applied: give every face UVs, or use constant values for \
                     this object's maps",
                    self.src.show(mesh_rel.get_ref()).display()
                ),
            ));
        }
        Ok(Object {
            name: o.name.clone().unwrap_or_else(|| {
                Path::new(mesh_rel.get_ref())
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| format!("object {i}"))
            }),
            mesh,
            material,
            transform: transform_of(o),
            placement: glam::Mat4::IDENTITY,
        })
    }

    /// `[environment]`: a map or a generated one, and how it is used.
    pub(super) fn environment(
        &self,
        e: &Spanned<EnvironmentFile>,
    ) -> Result<crate::scene::environment::Environment> {
        use crate::scene::environment::{EnvBackground, EnvImage, EnvSource, Environment};
        let f = e.get_ref();
        let source = match (&f.map, &f.generated) {
            (Some(_), Some(g)) => {
                return Err(self.err_at(g.span(), "give `map` or `generated`, not both"))
            }
            (Some(m), None) => {
                let bytes = self.read(m, crate::input::MAX_IMAGE_FILE_BYTES, "an environment map")?;
                let name = self.src.show(m.get_ref());
                EnvSource::Map(
                    EnvImage::decode(&name, &bytes).map_err(|err| self.err_at(m.span(), err.to_string()))?,
                )
            }
            (None, Some(g)) => match g.get_ref().as_str() {
                "studio" => EnvSource::Studio,
                "room" => EnvSource::Room,
                "sky" => {
                    let sun = f.sun.as_ref().map_or(Vec3::new(0.3, 0.6, -0.74), |s| s.get_ref().vec3());
                    if sun.length() <= 1e-6 || !sun.is_finite() {
                        let span = f.sun.as_ref().map_or(g.span(), |s| s.span());
                        return Err(self.err_at(span, "`sun` is a direction: give a non-zero vector"));
                    }
                    let turbidity = match &f.turbidity {
                        None => 3.0,
                        Some(t) if crate::scene::sky::TURBIDITY_RANGE.contains(&(*t.get_ref() as f64)) => *t.get_ref(),
                        Some(t) => {
                            return Err(self.err_at(
                                t.span(),
                                format!(
                                    "turbidity {} is outside 2..=10, the range Preetham's sky was fitted for",
                                    t.get_ref()
                                ),
                            ))
                        }
                    };
                    EnvSource::Sky { sun: sun.normalize(), turbidity }
                }
                "uniform" => EnvSource::Uniform(f.color.as_ref().map_or(Vec3::ONE, |c| c.0).to_array()),
                other => {
                    return Err(self.err_at(
                        g.span(),
                        format!("unknown generated environment {other:?}: use \"room\", \"studio\", \"sky\" or \"uniform\""),
                    ))
                }
            },
            (None, None) => {
                return Err(self.err_at(e.span(), "[environment] needs `map = \"file.hdr\"` or `generated = \"room\" | \"studio\" | \"sky\" | \"uniform\"`"))
            }
        };
        let background = match f
            .background
            .as_ref()
            .map(|b| (b.get_ref().as_str(), b.span()))
        {
            None | Some(("map", _)) => EnvBackground::Map,
            Some(("blur", _)) => EnvBackground::Blur,
            Some(("ambient", _)) => EnvBackground::Ambient,
            Some((other, span)) => {
                return Err(self.err_at(
                    span,
                    format!("unknown background {other:?}: use \"map\", \"blur\" or \"ambient\""),
                ))
            }
        };
        let intensity = f.intensity.as_ref().map_or(1.0, |v| v.0);
        if intensity as f64 > crate::scene::environment::MAX_INTENSITY {
            return Err(self.err_at(
                e.span(),
                format!(
                    "`intensity` {intensity} is past {:e}: the map's radiance is scaled by it, \
                     and light that bright overflows the frame's floats; scale the exposure instead",
                    crate::scene::environment::MAX_INTENSITY
                ),
            ));
        }
        Ok(Environment {
            intensity,
            rotation_deg: f.rotation.as_ref().map_or(0.0, |v| v.0),
            background,
            keep_ambient: f.keep_ambient.unwrap_or(false),
            specular_occlusion: f.specular_occlusion.unwrap_or(false),
            energy_compensation: f.energy_compensation.unwrap_or(false),
            ..Environment::new(source)
        })
    }

    /// Loads every `[[light]]`.
    pub(super) fn lights(&self, lights: &[LightFile], scene: &mut Scene) -> Result<()> {
        for (i, l) in lights.iter().enumerate() {
            let light = self.light(i, l)?;
            scene.lights.push(light);
        }
        Ok(())
    }

    pub(super) fn light(&self, i: usize, l: &LightFile) -> Result<Light> {
        let kind = l.kind.as_ref().map_or("point", |k| k.get_ref().as_str());
        let kind_span = l.kind.as_ref().map_or(0..0, |k| k.span());
        let at = |what: &str| {
            self.err_at(
                kind_span.clone(),
                format!("light {} ({kind}) needs `{what}`", i + 1),
            )
        };
        let direction = match &l.direction {
            Some(d) => {
                let v = d.get_ref().vec3();
                if v.length_squared() <= 1e-24 || !v.is_finite() {
                    return Err(self.err_at(d.span(), "direction must be a non-zero vector"));
                }
                Some(v.normalize())
            }
            None => None,
        };
        let light_kind = match kind {
            "point" => LightKind::Point,
            "spot" => {
                let outer = l.outer.as_ref().map_or(30.0, |o| o.get_ref().0);
                let inner = l.inner.as_ref().map_or(outer * 0.8, |i| i.get_ref().0);
                if !(0.0 < outer && outer < 89.0) {
                    let span = l.outer.as_ref().map_or(kind_span.clone(), |o| o.span());
                    return Err(self.err_at(
                        span,
                        format!("`outer` {outer}: a spot light's outer half angle must be above 0 and below 89 degrees"),
                    ));
                }
                if !(0.0 <= inner && inner <= outer) {
                    let span = l.inner.as_ref().map_or(kind_span.clone(), |i| i.span());
                    return Err(self.err_at(
                        span,
                        format!("`inner` {inner}: give 0 ≤ inner ≤ outer ({outer}) degrees"),
                    ));
                }
                LightKind::Spot {
                    direction: direction.ok_or_else(|| at("direction"))?,
                    inner_deg: inner,
                    outer_deg: outer,
                }
            }
            "directional" => LightKind::Directional {
                direction: direction.ok_or_else(|| at("direction"))?,
            },
            other => {
                return Err(self.err_at(
                    kind_span,
                    format!(
                        "unknown light kind {other:?}: use \"point\", \"spot\" or \"directional\""
                    ),
                ));
            }
        };
        let position = match (&l.position, kind) {
            (Some(p), _) => p.vec3(),
            (None, "directional") => Vec3::ZERO,
            (None, _) => return Err(at("position")),
        };
        Ok(Light {
            kind: light_kind,
            position,
            color: l.color.as_ref().map_or(Vec3::ONE, |c| c.0),
            intensity: l.intensity.as_ref().map_or(50.0, |v| v.0),
            shadow: l.shadow.unwrap_or(true),
            shadow_map_size: l.shadow_map_size.as_ref().map(|s| s.0),
            range: l.range.as_ref().map(|r| r.get_ref().0),
            spot_ramp: match &l.falloff {
                None => SpotRamp::Smoothstep,
                Some(f) => match f.get_ref().as_str() {
                    "smoothstep" => SpotRamp::Smoothstep,
                    "gltf" => SpotRamp::Squared,
                    other => {
                        return Err(self.err_at(
                            f.span(),
                            format!("`falloff` {other:?}: give \"smoothstep\" (pbr-gl's) or \"gltf\" (KHR_lights_punctual's t²)"),
                        ))
                    }
                },
            },
        })
    }
}

pub(super) fn transform_of(o: &ObjectFile) -> Transform {
    Transform {
        translate: o.translate.as_ref().map_or(Vec3::ZERO, Point::vec3),
        rotate_deg: o.rotate.as_ref().map_or(Vec3::ZERO, Point::vec3),
        scale: o.scale.as_ref().map_or(Vec3::ONE, |s| s.0),
    }
}

pub(super) fn orbit_rig(o: &OrbitRigFile) -> OrbitRig {
    let d = OrbitRig::default();
    OrbitRig {
        count: o.count.as_ref().map_or(d.count, |c| c.0),
        radius: o.radius.as_ref().map_or(d.radius, |r| r.0),
        center: o.center.as_ref().map_or(d.center, Point::vec3),
        color: o.color.as_ref().map_or(d.color, |c| c.0),
        intensity: o.intensity.as_ref().map_or(d.intensity, |v| v.0),
        elevation_deg: o.elevation.as_ref().map_or(d.elevation_deg, |v| v.0),
        swing_deg: o.swing.as_ref().map_or(d.swing_deg, |v| v.0),
    }
}
