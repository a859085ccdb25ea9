//! `pbr_gl.Scene`: a scene to render, and the edits a dataset script makes between renders.
//!
//! The scene is shared copy-on-write with the renderers' threads: a render takes a snapshot
//! (an `Arc`), an edit copies only when a snapshot is still held, and the renderer uploads
//! only what an edit changed.

use crate::camera::Camera;
use crate::convert::{mat4_from_rows, rows_f32, rows_of, set_material, toml_of, vec3};
use crate::errors::OrPy;
use numpy::PyArray2;
use pbr_gl::scene::environment::{EnvBackground, Environment};
use pbr_gl::scene::{Light, MeshData, Object, Transform};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};

/// A scene: objects, lights, an environment, a camera and render settings. Load one
/// (`Scene.load`: a scene file, .gltf or .glb), start from the built-in default
/// (`Scene.default()`) or an empty one (`Scene.empty()`), and edit it in place.
#[pyclass(module = "pbr_gl", frozen)]
pub struct Scene {
    inner: Mutex<Arc<pbr_gl::Scene>>,
}

impl Scene {
    fn of(scene: pbr_gl::Scene) -> Self {
        Scene {
            inner: Mutex::new(Arc::new(scene)),
        }
    }

    /// The scene as it is now, shared (cheap).
    pub fn snapshot(&self) -> Arc<pbr_gl::Scene> {
        self.lock().clone()
    }

    fn lock(&self) -> MutexGuard<'_, Arc<pbr_gl::Scene>> {
        self.inner.lock().expect("not poisoned")
    }

    /// Edits the scene in place, copying it first only if a render still holds this version
    /// (its maps and environment are big). `f` checks before it changes anything: an error
    /// leaves the scene as it was.
    fn edit<T>(&self, f: impl FnOnce(&mut pbr_gl::Scene) -> PyResult<T>) -> PyResult<T> {
        let mut guard = self.lock();
        f(Arc::make_mut(&mut guard))
    }

    /// Edits object `index` (Python's negative indices count from the end).
    fn edit_object<T>(
        &self,
        index: isize,
        f: impl FnOnce(&mut Object) -> PyResult<T>,
    ) -> PyResult<T> {
        self.edit(|s| {
            let i = object_index(s, index)?;
            f(&mut s.objects[i])
        })
    }
}

fn object_index(s: &pbr_gl::Scene, index: isize) -> PyResult<usize> {
    let n = s.objects.len() as isize;
    let i = if index < 0 { index + n } else { index };
    if i < 0 || i >= n {
        return Err(PyIndexError::new_err(format!(
            "object {index}: the scene has {n} objects (0 to {})",
            n - 1
        )));
    }
    Ok(i as usize)
}

#[pymethods]
impl Scene {
    /// Loads a scene file (.toml), or a glTF model (.gltf / .glb, framed by its own first
    /// camera or one that sees it whole, lit by its own lights or the viewer's room).
    /// `look`: "viewer" (what glTF viewers show: the room environment, PBR Neutral, sRGB,
    /// 4 x multisampling; a glTF file's default) or "paper" (the paper's frame: a scene
    /// file's default); None: the file's own.
    #[staticmethod]
    #[pyo3(signature = (path, look = None))]
    fn load(py: Python<'_>, path: PathBuf, look: Option<&str>) -> PyResult<Self> {
        let look = match look {
            None => None,
            Some("paper") => Some(pbr_gl::scene::Look::Paper),
            Some("viewer") => Some(pbr_gl::scene::Look::Viewer),
            Some(other) => {
                return Err(PyValueError::new_err(format!(
                    "look {other:?}: give \"paper\" or \"viewer\""
                )))
            }
        };
        let scene = py
            .detach(|| pbr_gl::Scene::load_with(&path, look))
            .or_py()?;
        Ok(Scene::of(scene))
    }

    /// The built-in default scene (a stone floor and five of the paper's materials).
    #[staticmethod]
    fn default(py: Python<'_>) -> PyResult<Self> {
        let scene = py.detach(pbr_gl::Scene::default_scene).or_py()?;
        Ok(Scene::of(scene))
    }

    /// A scene with no objects and no lights: the default camera and render settings.
    #[staticmethod]
    fn empty() -> Self {
        Scene::of(pbr_gl::Scene::default())
    }

    /// Parses scene-file text; its relative paths are relative to `base`.
    #[staticmethod]
    #[pyo3(signature = (text, base = PathBuf::from(".")))]
    fn from_toml(text: &str, base: PathBuf) -> PyResult<Self> {
        let scene = pbr_gl::Scene::from_toml(text, "<text>", &base).or_py()?;
        Ok(Scene::of(scene))
    }

    /// A copy to edit separately (meshes and images are shared, not copied).
    fn copy(&self) -> Self {
        Scene::of((*self.snapshot()).clone())
    }

    /// The scene's own camera (renders use it when given none).
    #[getter]
    fn get_camera(&self) -> Camera {
        Camera {
            inner: self.lock().camera,
        }
    }

    #[setter]
    fn set_camera(&self, camera: PyRef<'_, Camera>) -> PyResult<()> {
        let c = camera.inner;
        self.edit(|s| {
            s.camera = c;
            Ok(())
        })
    }

    /// The image size renders use when given none, (width, height).
    #[getter]
    fn get_size(&self) -> (u32, u32) {
        let s = self.lock();
        (s.render.width, s.render.height)
    }

    #[setter]
    fn set_size(&self, size: (u32, u32)) -> PyResult<()> {
        self.apply_render(vec![
            ("width".into(), toml::Value::Integer(size.0.into())),
            ("height".into(), toml::Value::Integer(size.1.into())),
        ])
    }

    /// The objects' world-space bounding box, (min, max).
    #[getter]
    fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let (lo, hi) = self.lock().bounds();
        (lo.to_array(), hi.to_array())
    }

    /// The objects' names, in order: object `i` has id `i + 1` in `Output.ids`.
    #[getter]
    fn objects(&self) -> Vec<String> {
        self.lock().objects.iter().map(|o| o.name.clone()).collect()
    }

    /// Adds a triangle mesh: `vertices` (N, 3), `faces` (M, 3) vertex indices wound
    /// counter-clockwise seen from the front, optional `normals` (N, 3) (else smooth ones)
    /// and `uvs` (N, 2); a constant material; `pose` a 4x4 object-to-world matrix. Returns the
    /// object's index.
    #[pyo3(signature = (vertices, faces, *, normals = None, uvs = None, name = "mesh", albedo = [0.5, 0.5, 0.5], metalness = 0.0, roughness = 0.5, emissive = None, pose = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &self,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        uvs: Option<&Bound<'_, PyAny>>,
        name: &str,
        albedo: [f64; 3],
        metalness: f64,
        roughness: f64,
        emissive: Option<[f64; 3]>,
        pose: Option<Vec<Vec<f64>>>,
    ) -> PyResult<usize> {
        let positions = rows_f32::<3>(vertices, "vertices")?;
        let indices = crate::convert::faces(faces, positions.len())?;
        let n = positions.len();
        let normals = normals.map(|a| rows_f32::<3>(a, "normals")).transpose()?;
        let uvs = uvs.map(|a| rows_f32::<2>(a, "uvs")).transpose()?;
        for (what, len) in [
            ("normals", normals.as_ref().map(Vec::len)),
            ("uvs", uvs.as_ref().map(Vec::len)),
        ] {
            if let Some(len) = len.filter(|&l| l != n) {
                return Err(PyValueError::new_err(format!(
                    "{what}: {len} rows for {n} vertices; give one a vertex"
                )));
            }
        }
        let mesh = MeshData::from_triangles(name, positions, normals, uvs, indices).or_py()?;
        self.add(name, mesh, albedo, metalness, roughness, emissive, pose)
    }

    /// Adds a generated shape: "sphere" (radius `size` / 2), "cube" (edge `size`), "plane"
    /// (`size` x `size`, facing +Y) or "torus". Returns the object's index.
    #[pyo3(signature = (shape, *, size = 1.0, name = None, albedo = [0.5, 0.5, 0.5], metalness = 0.0, roughness = 0.5, emissive = None, pose = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_shape(
        &self,
        shape: &str,
        size: f32,
        name: Option<&str>,
        albedo: [f64; 3],
        metalness: f64,
        roughness: f64,
        emissive: Option<[f64; 3]>,
        pose: Option<Vec<Vec<f64>>>,
    ) -> PyResult<usize> {
        if !(size > 0.0 && size.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "size {size}: give a number > 0"
            )));
        }
        let mesh = match shape {
            "sphere" => MeshData::uv_sphere(size / 2.0, 64, 32),
            "cube" => MeshData::cuboid(glam::Vec3::splat(size)),
            "plane" => MeshData::plane(size, size, 1.0),
            "torus" => MeshData::torus(size * 0.35, size * 0.15, 64, 32),
            other => {
                return Err(PyValueError::new_err(format!(
                    "shape {other:?}: give \"sphere\", \"cube\", \"plane\" or \"torus\""
                )))
            }
        };
        self.add(
            name.unwrap_or(shape),
            mesh,
            albedo,
            metalness,
            roughness,
            emissive,
            pose,
        )
    }

    /// Adds the objects of a model file (.obj, .gltf, .glb) with their own materials, placed
    /// by `pose` (4x4) after the file's own placement. Returns their indices.
    #[pyo3(signature = (path, *, pose = None))]
    fn add_file(
        &self,
        py: Python<'_>,
        path: PathBuf,
        pose: Option<Vec<Vec<f64>>>,
    ) -> PyResult<Vec<usize>> {
        let m = pose.map(|p| mat4_from_rows(&p, "pose")).transpose()?;
        let objects: Vec<Object> = py
            .detach(|| -> pbr_gl::Result<Vec<Object>> {
                if pbr_gl::scene::is_gltf(&path) {
                    Ok(pbr_gl::Scene::from_gltf(&path, None)?.objects)
                } else {
                    let mesh = MeshData::load_obj(&path)?;
                    let name = path
                        .file_stem()
                        .map_or("obj".into(), |s| s.to_string_lossy().into_owned());
                    Ok(vec![Object::new(
                        name,
                        Arc::new(mesh),
                        Default::default(),
                        Transform::default(),
                    )])
                }
            })
            .or_py()?;
        self.edit(|s| {
            check_count(s, objects.len())?;
            let first = s.objects.len();
            for mut o in objects {
                if let Some(m) = m {
                    o.placement = m * o.model_matrix();
                    o.transform = Transform::default();
                }
                s.objects.push(o);
            }
            Ok((first..s.objects.len()).collect())
        })
    }

    /// Object `index`'s 4x4 object-to-world matrix.
    fn pose<'py>(&self, py: Python<'py>, index: isize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.snapshot();
        let m = s.objects[object_index(&s, index)?].model_matrix();
        Ok(PyArray2::from_vec2(py, &rows_of(m).map(|r| r.to_vec())).expect("4x4"))
    }

    /// Places object `index` by a 4x4 object-to-world matrix (replacing its placement).
    fn set_pose(&self, index: isize, pose: Vec<Vec<f64>>) -> PyResult<()> {
        let m = mat4_from_rows(&pose, "pose")?;
        if m.determinant().abs() < 1e-20 {
            return Err(PyValueError::new_err(
                "pose: the matrix collapses the object (determinant 0)",
            ));
        }
        self.edit_object(index, |o| {
            o.placement = m;
            o.transform = Transform::default();
            Ok(())
        })
    }

    /// Removes object `index`; the objects after it move down by one (and so do their ids).
    fn remove_object(&self, index: isize) -> PyResult<()> {
        self.edit(|s| {
            let i = object_index(s, index)?;
            s.objects.remove(i);
            Ok(())
        })
    }

    /// Changes object `index`'s material: each value given replaces that map by a constant
    /// (albedo and emissive linear RGB; metalness and roughness 0 to 1).
    #[pyo3(signature = (index, *, albedo = None, metalness = None, roughness = None, emissive = None))]
    fn set_material(
        &self,
        index: isize,
        albedo: Option<[f64; 3]>,
        metalness: Option<f64>,
        roughness: Option<f64>,
        emissive: Option<[f64; 3]>,
    ) -> PyResult<()> {
        self.edit_object(index, |o| {
            set_material(&mut o.material, albedo, metalness, roughness, emissive)
        })
    }

    /// The lights, as dicts (kind, position, direction, color, intensity, shadow).
    #[getter]
    fn lights<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.snapshot()
            .lights
            .iter()
            .map(|l| {
                let d = PyDict::new(py);
                let (kind, direction) = match l.kind {
                    pbr_gl::scene::LightKind::Point => ("point", None),
                    pbr_gl::scene::LightKind::Spot { direction, .. } => ("spot", Some(direction)),
                    pbr_gl::scene::LightKind::Directional { direction } => {
                        ("directional", Some(direction))
                    }
                };
                d.set_item("kind", kind)?;
                d.set_item("position", l.position.to_array())?;
                d.set_item("direction", direction.map(|v| v.to_array()))?;
                d.set_item("color", l.color.to_array())?;
                d.set_item("intensity", l.intensity)?;
                d.set_item("shadow", l.shadow)?;
                Ok(d)
            })
            .collect()
    }

    /// Adds a light: "point" (at `position`), "spot" (at `position`, along `direction`, cone
    /// `inner_deg` to `outer_deg`) or "directional" (travelling along `direction`), of linear
    /// `color` times `intensity` (W/sr for point and spot lights, irradiance for directional
    /// ones), casting a shadow unless `shadow=False`. Returns its index.
    #[pyo3(signature = (kind = "point", *, position = [0.0, 3.0, 0.0], direction = [0.0, -1.0, 0.0], color = [1.0, 1.0, 1.0], intensity = 10.0, shadow = true, inner_deg = 20.0, outer_deg = 30.0))]
    #[allow(clippy::too_many_arguments)]
    fn add_light(
        &self,
        kind: &str,
        position: [f64; 3],
        direction: [f64; 3],
        color: [f64; 3],
        intensity: f32,
        shadow: bool,
        inner_deg: f32,
        outer_deg: f32,
    ) -> PyResult<usize> {
        let (p, d, c) = (vec3(position), vec3(direction), vec3(color));
        let mut light = match kind {
            "point" => Light::point(p, c, intensity),
            "spot" => Light::spot(p, d, inner_deg, outer_deg, c, intensity),
            "directional" => Light::directional(d, c, intensity),
            other => {
                return Err(PyValueError::new_err(format!(
                    "light kind {other:?}: give \"point\", \"spot\" or \"directional\""
                )))
            }
        };
        light.shadow = shadow;
        light.validate().or_py()?;
        self.edit(|s| {
            if s.lights.len() >= pbr_gl::scene::MAX_LIGHTS {
                return Err(PyValueError::new_err(format!(
                    "at most {} lights in a scene",
                    pbr_gl::scene::MAX_LIGHTS
                )));
            }
            s.lights.push(light);
            Ok(s.lights.len() - 1)
        })
    }

    /// Removes light `index`.
    fn remove_light(&self, index: usize) -> PyResult<()> {
        self.edit(|s| {
            if index >= s.lights.len() {
                return Err(PyIndexError::new_err(format!(
                    "light {index}: the scene has {} lights",
                    s.lights.len()
                )));
            }
            s.lights.remove(index);
            Ok(())
        })
    }

    /// Removes every light (the original's orbiting rig too).
    fn clear_lights(&self) -> PyResult<()> {
        self.edit(|s| {
            s.lights.clear();
            s.orbit = None;
            Ok(())
        })
    }

    /// Lights the scene by an environment: "studio", "room", "sky" (built in), the path of an
    /// equirectangular .hdr / .exr, or None for none. `background`: "map", "blur" or
    /// "ambient" (the flat ambient colour).
    #[pyo3(signature = (source, *, intensity = 1.0, rotation_deg = 0.0, background = "map"))]
    fn set_environment(
        &self,
        py: Python<'_>,
        source: Option<String>,
        intensity: f32,
        rotation_deg: f32,
        background: &str,
    ) -> PyResult<()> {
        let background = match background {
            "map" => EnvBackground::Map,
            "blur" => EnvBackground::Blur,
            "ambient" => EnvBackground::Ambient,
            other => {
                return Err(PyValueError::new_err(format!(
                    "background {other:?}: give \"map\", \"blur\" or \"ambient\""
                )))
            }
        };
        if !(intensity >= 0.0 && intensity.is_finite() && rotation_deg.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "intensity {intensity} / rotation_deg {rotation_deg}: give finite values, intensity >= 0"
            )));
        }
        let env: Option<Environment> = match source {
            None => None,
            Some(spec) => {
                let mut env = py
                    .detach(|| pbr_gl::scene::environment_named(&spec))
                    .or_py()?;
                env.intensity = intensity;
                env.rotation_deg = rotation_deg;
                env.background = background;
                Some(env)
            }
        };
        self.edit(|s| {
            s.environment = env;
            Ok(())
        })
    }

    /// Sets `[render]` settings by their scene-file keys (docs/scene-format.md), checked
    /// together: `scene.set_render(exposure=1.5, tonemap="aces", aa="fxaa")`.
    #[pyo3(signature = (**settings))]
    fn set_render(&self, settings: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let mut values = Vec::new();
        for (k, v) in settings.into_iter().flat_map(|d| d.iter()) {
            values.push((k.extract::<String>()?, toml_of(&v)?));
        }
        self.apply_render(values)
    }

    /// The `[render]` settings, by scene-file key, each as the word the command line takes.
    #[getter]
    fn render_settings(&self) -> std::collections::BTreeMap<&'static str, String> {
        let r = self.lock().render.clone();
        pbr_gl::scene::declared::all()
            .iter()
            .map(|s| (s.key, s.get(&r)))
            .collect()
    }

    fn __repr__(&self) -> String {
        let s = self.lock();
        format!(
            "Scene({} objects, {} lights, environment: {}, {}x{})",
            s.objects.len(),
            s.lights.len() + s.orbit.map_or(0, |o| o.count as usize),
            if s.environment.is_some() { "yes" } else { "no" },
            s.render.width,
            s.render.height
        )
    }
}

impl Scene {
    /// Sets render settings by key, then checks them together.
    fn apply_render(&self, values: Vec<(String, toml::Value)>) -> PyResult<()> {
        use pbr_gl::scene::declared::{set, Given};
        self.edit(|s| {
            let mut r = s.render.clone();
            for (k, v) in &values {
                set(&mut r, k, Given::Toml(v))
                    .map_err(|e| PyValueError::new_err(format!("{k}: {e}")))?;
            }
            r.validate().or_py()?;
            s.render = r;
            Ok(())
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn add(
        &self,
        name: &str,
        mesh: MeshData,
        albedo: [f64; 3],
        metalness: f64,
        roughness: f64,
        emissive: Option<[f64; 3]>,
        pose: Option<Vec<Vec<f64>>>,
    ) -> PyResult<usize> {
        let mut material = pbr_gl::Material::default();
        set_material(
            &mut material,
            Some(albedo),
            Some(metalness),
            Some(roughness),
            emissive,
        )?;
        let mut o = Object::new(name, Arc::new(mesh), material, Transform::default());
        if let Some(p) = pose {
            o.placement = mat4_from_rows(&p, "pose")?;
        }
        self.edit(|s| {
            check_count(s, 1)?;
            s.objects.push(o);
            Ok(s.objects.len() - 1)
        })
    }
}

/// Refuses `more` objects beyond the scene's limit (before any is added).
fn check_count(s: &pbr_gl::Scene, more: usize) -> PyResult<()> {
    if s.objects.len() + more > pbr_gl::scene::MAX_SCENE_OBJECTS {
        return Err(PyValueError::new_err(format!(
            "at most {} objects in a scene",
            pbr_gl::scene::MAX_SCENE_OBJECTS
        )));
    }
    Ok(())
}
