//! A glTF file as a scene: its objects, lights and cameras placed, then the look's settings,
//! the camera (the file's or a framing one) and, in the paper's look, the rig for a file
//! without lights.

use super::*;

impl Scene {
    /// A glTF file as a scene, in the viewer look ([`Look::Viewer`]): its default scene (or
    /// first), its camera number `camera` (by default its first; with none, a front view from
    /// 15° above framed to the bounds), its own lights, the neutral room environment.
    pub fn from_gltf(path: impl AsRef<Path>, camera: Option<usize>) -> Result<Self> {
        Self::from_gltf_with(path, camera, Look::Viewer)
    }

    /// [`Scene::from_gltf`] in the given look. In the paper's: the default render settings,
    /// no environment, with no lights of its own the original's rig scaled to the bounds (as
    /// the default scene has it), and without a camera a three-quarter view from the front
    /// (+Z, glTF's forward), 60° round towards +X and 20° up.
    pub fn from_gltf_with(
        path: impl AsRef<Path>,
        camera: Option<usize>,
        look: Look,
    ) -> Result<Self> {
        let start = std::time::Instant::now();
        let path = path.as_ref();
        let scene = Self::from_loaded_gltf(gltf::load(path)?, path, camera, look)?;
        log::debug!(
            "glTF {} loaded ({} objects, {} lights) in {:.1} ms",
            path.display(),
            scene.objects.len(),
            scene.lights.len(),
            start.elapsed().as_secs_f64() * 1e3
        );
        Ok(scene)
    }

    /// [`Scene::from_gltf_with`] of a file already read (`path` names it in messages).
    pub(crate) fn from_loaded_gltf(
        mut g: gltf::GltfScene,
        path: &Path,
        camera: Option<usize>,
        look: Look,
    ) -> Result<Self> {
        let cameras = std::mem::take(&mut g.cameras);
        let mut scene = Scene {
            render: look.settings(),
            environment: look.environment(),
            ..Scene::default()
        };
        scene.add_gltf_scene(g, Transform::default());
        check_loaded(&scene, path)?;
        let chosen = match camera {
            Some(i) if i >= cameras.len() => {
                return Err(crate::Error::gltf(
                    path,
                    "/cameras",
                    format!(
                        "--camera {i}: the file's scene places {} cameras (numbered from 0)",
                        cameras.len()
                    ),
                ))
            }
            Some(i) => cameras.get(i),
            None => cameras.first(),
        };
        if scene.lights.is_empty() && look == Look::Paper {
            scene.orbit = Some(rig_for(&scene));
        }
        match chosen {
            Some(c) => scene.use_camera(c),
            None => {
                // glTF assets face +Z: seen from the front, a little above (three-quarter in
                // the paper's look).
                let (theta_deg, phi_deg) = match look {
                    Look::Paper => (60.0, 20.0),
                    Look::Viewer => look.orbit(),
                };
                scene.camera = Camera {
                    theta_deg,
                    phi_deg,
                    ..Camera::default()
                };
                file::frame_scene(&mut scene, true);
            }
        }
        Ok(scene)
    }

    /// Adds a glTF file's scene (objects and lights) to this scene, placed by `transform`.
    pub fn add_gltf(&mut self, path: impl AsRef<Path>, transform: Transform) -> Result<()> {
        let g = gltf::load(path.as_ref())?;
        self.add_gltf_scene(g, transform);
        check_loaded(self, path.as_ref())
    }

    pub(crate) fn add_gltf_scene(&mut self, g: gltf::GltfScene, transform: Transform) {
        let m = transform.matrix();
        for mut o in g.objects {
            o.transform = transform;
            self.objects.push(o);
        }
        for mut l in g.lights {
            l.position = m.transform_point3(l.position);
            match &mut l.kind {
                LightKind::Point => {}
                LightKind::Spot { direction, .. } | LightKind::Directional { direction } => {
                    *direction = m.transform_vector3(*direction).normalize_or(Vec3::NEG_Y);
                }
            }
            self.lights.push(l);
        }
    }

    /// Looks through a glTF camera: its projection, its eye and view direction (the orbit
    /// target put where the view passes nearest the scene's centre), and the image shaped by
    /// its aspect ratio at the default size's longer side.
    fn use_camera(&mut self, c: &gltf::GltfCamera) {
        let (lo, hi) = self.bounds();
        let (center, radius) = ((lo + hi) / 2.0, (hi - lo).length() / 2.0);
        let mut camera = c.camera;
        let eye = camera.eye();
        let forward = (camera.target - eye).normalize_or(Vec3::NEG_Z);
        let along = (center - eye).dot(forward);
        if along > camera.near {
            camera.target = eye + forward * along;
            camera.set_eye(eye);
        }
        // No zfar (glTF's infinite projection) or one far beyond the scene: just past it.
        camera.far = camera
            .far
            .min(((center - eye).length() + 2.0 * radius).max(camera.near * 10.0));
        // A 24-bit depth buffer keeps ~10⁶ steps apart: a znear far under that of the far
        // plane leaves none for the scene.
        if camera.near < camera.far * 1e-6 {
            log::warn!(
                "camera {:?}: znear {} is under a millionth of the far plane {}; taken as {} (depth precision)",
                c.name,
                camera.near,
                camera.far,
                camera.far * 1e-6
            );
            camera.near = camera.far * 1e-6;
        }
        self.camera = camera;
        if let Some(given) = c.aspect.filter(|a| a.is_finite() && *a > 0.0) {
            let aspect = given.clamp(1.0 / 16.0, 16.0);
            if aspect != given {
                log::warn!(
                    "camera {:?}: aspect ratio {given} taken as {aspect} (an image of at most 16:1)",
                    c.name
                );
            }
            let side = self.render.width.max(self.render.height) as f32;
            let (w, h) = if aspect >= 1.0 {
                (side, side / aspect)
            } else {
                (side * aspect, side)
            };
            self.render.width = (w.round() as u32).clamp(1, MAX_SIZE);
            self.render.height = (h.round() as u32).clamp(1, MAX_SIZE);
        }
    }
}

/// The object count and memory budget of a scene built from glTF files.
fn check_loaded(scene: &Scene, path: &Path) -> Result<()> {
    if scene.objects.len() > MAX_SCENE_OBJECTS {
        return Err(crate::Error::gltf(
            path,
            "",
            format!(
                "makes {} objects (primitives × nodes); at most {MAX_SCENE_OBJECTS} fit in a scene",
                scene.objects.len()
            ),
        ));
    }
    let (lo, hi) = scene.bounds();
    if !(hi - lo).length().is_finite() {
        return Err(crate::Error::gltf(
            path,
            "",
            format!(
                "places its objects between {lo} and {hi}: too far apart to frame or to shade in 32-bit floats; fix the node transforms or the positions"
            ),
        ));
    }
    budget::check(budget::items(scene), None)
        .map_err(|m| crate::Error::gltf(path, "", format!("the scene {m}")))
}

/// The default scene's rig (radius 9, elevation 35° ± 15°, 413.27 in all) moved to the scene's
/// centre and scaled to its size: the radius 1.6 times the bounding sphere's (the default
/// scene's proportion), the intensity by the radius squared, so the centre is lit as there.
fn rig_for(scene: &Scene) -> OrbitRig {
    let (lo, hi) = scene.bounds();
    let radius = ((hi - lo).length() / 2.0).max(1e-3) * 1.6;
    OrbitRig {
        radius,
        center: (lo + hi) / 2.0,
        intensity: 413.27 * (radius / 9.0).powi(2),
        elevation_deg: 35.0,
        swing_deg: 15.0,
        ..OrbitRig::default()
    }
}
