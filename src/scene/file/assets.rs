//! The loading context: the file's text and where its files come from, errors at a position,
//! and the meshes and images it names, each read once, checked against the budget, and the
//! images decoded in parallel ahead of the objects.

use super::super::source::Source;
use super::super::{Channels, ImageData, MeshData, ScalarMap};
use super::schema::*;
use super::spans::*;
use super::values::*;
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

pub(super) struct Ctx<'a> {
    pub(super) text: &'a str,
    pub(super) name: &'a Path,
    pub(super) src: &'a dyn Source,
    pub(super) meshes: HashMap<String, Arc<MeshData>>,
    pub(super) images: HashMap<(String, bool), ImageData>,
}

impl Ctx<'_> {
    /// An error about the whole file (no line: the message names no position).
    pub(super) fn whole_file(&self, message: String) -> Error {
        Error::Scene {
            path: self.name.to_path_buf(),
            line: 0,
            column: 0,
            message,
        }
    }

    pub(super) fn err_at(&self, span: std::ops::Range<usize>, message: impl Into<String>) -> Error {
        let (line, column) = line_col(self.text, span.start);
        Error::Scene {
            path: self.name.to_path_buf(),
            line,
            column,
            message: message.into(),
        }
    }

    pub(super) fn read(&self, rel: &Spanned<String>, limit: u64, what: &str) -> Result<Vec<u8>> {
        self.src.read(rel.get_ref(), limit, what).map_err(|e| {
            self.err_at(
                rel.span(),
                format!(
                    "cannot read {}: {e}. Paths are relative to the scene file.",
                    self.src.show(rel.get_ref()).display()
                ),
            )
        })
    }

    pub(super) fn mesh(&mut self, rel: &Spanned<String>) -> Result<Arc<MeshData>> {
        if let Some(m) = self.meshes.get(rel.get_ref()) {
            return Ok(m.clone());
        }
        let bytes = self.read(rel, crate::scene::MAX_OBJ_BYTES as u64, "an OBJ mesh")?;
        let mesh = MeshData::from_obj_bytes(self.src.show(rel.get_ref()), &bytes)
            .map_err(|e| self.err_at(rel.span(), e.to_string()))?;
        let mesh = Arc::new(mesh);
        self.meshes.insert(rel.get_ref().clone(), mesh.clone());
        Ok(mesh)
    }

    pub(super) fn image(&mut self, rel: &Spanned<String>, channels: Channels) -> Result<ImageData> {
        let key = (rel.get_ref().clone(), channels == Channels::Rgb);
        if let Some(img) = self.images.get(&key) {
            return Ok(img.clone());
        }
        let bytes = self.read(rel, crate::input::MAX_IMAGE_FILE_BYTES, "an image")?;
        self.fits_budget(rel.get_ref(), &bytes, channels, &[])
            .map_err(|m| self.err_at(rel.span(), format!("the scene {m}")))?;
        let img = ImageData::decode(self.src.show(rel.get_ref()), &bytes, channels)
            .map_err(|e| self.err_at(rel.span(), e.to_string()))?;
        self.images.insert(key, img.clone());
        Ok(img)
    }

    /// Checks from the header of the map `rel`, before decoding (a small file may declare a huge
    /// image), that it fits the memory budget with the maps loaded so far and those `pending`;
    /// returns its cost, or `None` for a file with no header to read (the decoder says why).
    pub(super) fn fits_budget(
        &self,
        rel: &str,
        bytes: &[u8],
        channels: Channels,
        pending: &[(String, u64)],
    ) -> std::result::Result<Option<u64>, String> {
        let Some((w, h, sixteen)) = ImageData::peek(bytes) else {
            return Ok(None);
        };
        let cost = crate::scene::budget::image_cost(w, h, channels == Channels::Rgb, sixteen);
        let mut loaded: Vec<(String, u64)> = self
            .images
            .values()
            .map(|i| {
                (
                    i.name.display().to_string(),
                    crate::scene::budget::map_cost(i),
                )
            })
            .collect();
        loaded.extend_from_slice(pending);
        let name = format!("{} ({w}x{h})", self.src.show(rel).display());
        crate::scene::budget::check(loaded, Some((name, cost)))?;
        Ok(Some(cost))
    }

    /// Decodes the OBJ objects' maps ahead, on every core: the default scene's fifteen PNGs
    /// are most of its load time (docs/performance.md). Best effort: a map that cannot be
    /// read, would pass the budget or does not decode is left to [`Ctx::image`], which
    /// reports it with its line.
    pub(super) fn prefetch_images(&mut self, objects: &[ObjectFile]) {
        let path = |v: &Option<Spanned<MapValue>>| match v.as_ref().map(|v| v.get_ref()) {
            Some(MapValue::Path(p)) => Some(p.clone()),
            _ => None,
        };
        let mut wanted: Vec<(String, Channels)> = Vec::new();
        for o in objects.iter().filter(|o| o.gltf.is_none()) {
            let maps = [
                (path(&o.albedo), Channels::Rgb),
                (
                    o.normal.as_ref().map(|n| n.get_ref().clone()),
                    Channels::Rgb,
                ),
                (path(&o.metalness), Channels::First),
                (path(&o.roughness), Channels::First),
                (path(&o.occlusion), Channels::First),
            ];
            for (p, c) in maps {
                if let Some(p) = p.filter(|p| !wanted.iter().any(|(q, d)| q == p && *d == c)) {
                    wanted.push((p, c));
                }
            }
        }
        let mut costs: Vec<(String, u64)> = Vec::new();
        let mut jobs = Vec::new();
        for (rel, channels) in wanted {
            let Ok(bytes) = self
                .src
                .read(&rel, crate::input::MAX_IMAGE_FILE_BYTES, "an image")
            else {
                continue;
            };
            let cost = match self.fits_budget(&rel, &bytes, channels, &costs) {
                Ok(Some(cost)) => cost,
                Ok(None) => continue,
                Err(_) => break,
            };
            costs.push((rel.clone(), cost));
            jobs.push((self.src.show(&rel), rel, channels, bytes));
        }
        let decoded = crate::input::parallel_map(&jobs, |(shown, rel, c, bytes)| {
            let img = ImageData::decode(shown.clone(), bytes, *c).ok()?;
            Some(((rel.clone(), *c == Channels::Rgb), img))
        });
        self.images.extend(decoded.into_iter().flatten());
    }

    pub(super) fn scalar(&mut self, v: &Spanned<MapValue>, what: &str) -> Result<ScalarMap> {
        match v.get_ref() {
            MapValue::Number(x) if (0.0..=1.0).contains(x) => Ok(ScalarMap::Constant(*x)),
            MapValue::Number(x) => {
                Err(self.err_at(v.span(), format!("{what} must be in 0..=1, not {x}")))
            }
            MapValue::Path(p) => {
                let p = Spanned::new(v.span(), p.clone());
                Ok(ScalarMap::Image(self.image(&p, Channels::First)?))
            }
            MapValue::Rgb(_) => Err(self.err_at(
                v.span(),
                format!("{what} is one number in 0..=1 or a path to a PNG, not [r, g, b]"),
            )),
        }
    }
}
