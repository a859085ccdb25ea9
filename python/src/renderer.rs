//! `pbr_gl.Renderer`: a headless renderer on its own thread.
//!
//! GL contexts belong to the thread that made them current, and Python may call from any
//! thread; so each `Renderer` starts one thread that makes the EGL context, keeps it, and
//! renders the jobs it is sent. A call sends a job and waits for the answer with the GIL
//! released: other Python threads (and other renderers) run meanwhile.

use crate::camera::Camera;
use crate::errors::{to_py, DeviceError};
use crate::output::Output;
use crate::scene::Scene;
use numpy::ndarray::{Array2, Array3};
use numpy::IntoPyArray;
use pbr_gl::cache::Cache;
use pbr_gl::render::data::Data;
use pbr_gl::{DeviceChoice, HeadlessRenderer, View};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// Which arrays a render reads back.
#[derive(Clone, Copy, Debug, Default)]
struct Wanted {
    color: bool,
    hdr: bool,
    data: bool,
}

/// A render, sent to the renderer's thread.
struct Job {
    scene: Arc<pbr_gl::Scene>,
    view: View,
    wanted: Wanted,
    answer: Sender<pbr_gl::Result<Rendered>>,
}

/// What the renderer's thread sends back.
struct Rendered {
    color: Option<image::RgbaImage>,
    hdr: Option<image::Rgba32FImage>,
    data: Option<Data>,
}

/// The renderer's thread: its context, and the last scene it uploaded.
struct Thread {
    renderer: HeadlessRenderer,
    last: Option<(Arc<pbr_gl::Scene>, pbr_gl::GpuScene)>,
}

impl Thread {
    fn serve(mut self, jobs: Receiver<Job>) {
        for job in jobs {
            let done = self.render(&job);
            // The caller may have gone (an interrupted wait): nothing to answer then.
            let _ = job.answer.send(done);
        }
    }

    /// Renders one job, uploading only what changed since the last scene.
    fn render(&mut self, job: &Job) -> pbr_gl::Result<Rendered> {
        let r = self.renderer.renderer();
        let gpu = match self.last.take() {
            Some((scene, gpu)) if Arc::ptr_eq(&scene, &job.scene) => gpu,
            Some((scene, mut gpu)) => {
                r.update(&mut gpu, &scene, &job.scene)?;
                gpu
            }
            None => r.upload(&job.scene)?,
        };
        let gpu = &self.last.insert((job.scene.clone(), gpu)).1;
        let (color, hdr) = match job.wanted {
            Wanted { hdr: true, .. } => {
                let frame = r.render(gpu, &job.view)?;
                (Some(frame.image), Some(frame.luminance))
            }
            Wanted { color: true, .. } => (Some(r.render_image(gpu, &job.view)?), None),
            _ => (None, None),
        };
        let data = match job.wanted.data {
            true => Some(r.render_data(gpu, &job.view)?),
            false => None,
        };
        Ok(Rendered { color, hdr, data })
    }
}

/// A headless renderer: an EGL context on Mesa's software rasterizer by default (no GPU, no
/// X server), on its own thread. Make one per thread that renders at once (or share one:
/// calls then take turns).
#[pyclass(module = "pbr_gl", frozen)]
pub struct Renderer {
    jobs: Mutex<Option<Sender<Job>>>,
    thread: Mutex<Option<JoinHandle<()>>>,
    device: String,
}

#[pymethods]
impl Renderer {
    /// Makes the context and the renderer. `device`: "software" (Mesa's llvmpipe:
    /// reproducible pixels, the default), "hardware" (the first GPU; an error if none) or
    /// "auto" (a GPU if there is one). `cache`: where precomputed environments are kept
    /// between processes — None for the environment's choice (`PBR_GL_CACHE_DIR`, else
    /// ~/.cache/pbr-gl), a folder, or False for none.
    #[new]
    #[pyo3(signature = (device = "software", *, cache = None))]
    fn new(py: Python<'_>, device: &str, cache: Option<Bound<'_, PyAny>>) -> PyResult<Self> {
        let choice: DeviceChoice = device.parse().map_err(PyValueError::new_err)?;
        let cache = match cache {
            None => Cache::from_env(),
            Some(c) if c.is_instance_of::<PyBool>() => match c.extract::<bool>()? {
                true => Cache::from_env(),
                false => Cache::off(),
            },
            Some(c) => Cache::at(c.extract::<std::path::PathBuf>().map_err(|_| {
                PyTypeError::new_err(
                    "cache: a folder (str or os.PathLike), False for none, or None",
                )
            })?),
        };
        let (jobs, inbox) = channel::<Job>();
        let (ready, started) = channel::<pbr_gl::Result<String>>();
        let thread = std::thread::Builder::new()
            .name("pbr-gl renderer".into())
            .spawn(move || match HeadlessRenderer::new(choice) {
                Ok(mut renderer) => {
                    renderer.renderer().set_cache(cache);
                    let name = renderer.context().renderer.clone();
                    let _ = ready.send(Ok(name));
                    Thread {
                        renderer,
                        last: None,
                    }
                    .serve(inbox)
                }
                Err(e) => {
                    let _ = ready.send(Err(e));
                }
            })
            .map_err(|e| {
                DeviceError::new_err(format!("cannot start the renderer's thread: {e}"))
            })?;
        let device = py
            .detach(move || started.recv())
            .map_err(|_| DeviceError::new_err("the renderer's thread stopped while starting"))?
            .map_err(to_py)?;
        Ok(Renderer {
            jobs: Mutex::new(Some(jobs)),
            thread: Mutex::new(Some(thread)),
            device,
        })
    }

    /// The GL device's name (GL_RENDERER), e.g. "llvmpipe (LLVM 19.1.7, 256 bits)".
    #[getter]
    fn device(&self) -> &str {
        &self.device
    }

    /// Renders `scene` seen by `camera` (default: the scene's own) at `width` x `height`
    /// (default: the camera's calibrated size, else the scene's), reading back `outputs`:
    /// any of "color", "hdr", "depth", "normal", "ids". `depth`: "z" (along the view axis) or
    /// "ray" (distance from the eye); `normal_space`: "world" or "camera" (OpenCV axes).
    /// `time`: seconds, for the scene's animated lights. The GIL is released meanwhile.
    #[pyo3(signature = (scene, camera = None, *, width = None, height = None, outputs = vec!["color".to_string()], depth = "z", normal_space = "world", time = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &self,
        py: Python<'_>,
        scene: &Scene,
        camera: Option<PyRef<'_, Camera>>,
        width: Option<u32>,
        height: Option<u32>,
        outputs: Vec<String>,
        depth: &str,
        normal_space: &str,
        time: f32,
    ) -> PyResult<Output> {
        let options = Options::parse(&outputs, depth, normal_space)?;
        let snapshot = scene.snapshot();
        let mut view = View::of(&snapshot, time);
        if let Some(c) = camera {
            view.camera = c.inner;
        }
        let (w, h) = size(&view, width, height)?;
        view.settings.width = w;
        view.settings.height = h;
        let (answer, result) = channel();
        let job = Job {
            scene: snapshot.clone(),
            view: view.clone(),
            wanted: options.wanted,
            answer,
        };
        self.jobs
            .lock()
            .expect("not poisoned")
            .as_ref()
            .ok_or_else(|| DeviceError::new_err("this renderer is closed; make a new one"))?
            .send(job)
            .map_err(|_| {
                DeviceError::new_err("the renderer's thread has stopped; make a new renderer")
            })?;
        let rendered = py
            .detach(move || result.recv())
            .map_err(|_| DeviceError::new_err("the renderer's thread stopped while rendering"))?
            .map_err(to_py)?;
        options.output(py, rendered, &snapshot, &view)
    }

    /// Stops the renderer's thread and frees its context (also done when it is collected).
    fn close(&self, py: Python<'_>) {
        self.jobs.lock().expect("not poisoned").take();
        if let Some(t) = self.thread.lock().expect("not poisoned").take() {
            let _ = py.detach(|| t.join());
        }
    }

    fn __enter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&self, py: Python<'_>, _args: &Bound<'_, pyo3::types::PyTuple>) {
        self.close(py);
    }

    fn __repr__(&self) -> String {
        format!("Renderer(device={:?})", self.device)
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        self.jobs.get_mut().map(Option::take).ok();
        if let Ok(Some(t)) = self.thread.get_mut().map(Option::take) {
            let _ = t.join();
        }
    }
}

/// The image size: given, or the calibrated camera's, or the scene's; a calibrated camera
/// renders at its own size only (its pixels would not line up otherwise).
fn size(view: &View, width: Option<u32>, height: Option<u32>) -> PyResult<(u32, u32)> {
    let own = view.camera.intrinsics.map(|k| (k.width, k.height));
    let fallback = own.unwrap_or((view.settings.width, view.settings.height));
    let (w, h) = (width.unwrap_or(fallback.0), height.unwrap_or(fallback.1));
    if let Some((kw, kh)) = own {
        if (w, h) != (kw, kh) {
            return Err(PyValueError::new_err(format!(
                "the camera's intrinsics are for {kw}x{kh} pixels, not {w}x{h}: render at its size, or scale fx, fy, cx, cy"
            )));
        }
    }
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(PyValueError::new_err(format!(
            "image size {w}x{h}: give 1 to 16384 pixels each way"
        )));
    }
    Ok((w, h))
}

/// What to read back and how to present it.
struct Options {
    wanted: Wanted,
    names: Vec<String>,
    ray_depth: bool,
    camera_normals: bool,
}

const OUTPUTS: [&str; 5] = ["color", "hdr", "depth", "normal", "ids"];

impl Options {
    fn parse(outputs: &[String], depth: &str, normal_space: &str) -> PyResult<Self> {
        if outputs.is_empty() {
            return Err(PyValueError::new_err(format!(
                "outputs is empty: ask for some of {OUTPUTS:?}"
            )));
        }
        for o in outputs {
            if !OUTPUTS.contains(&o.as_str()) {
                return Err(PyValueError::new_err(format!(
                    "unknown output {o:?}: the outputs are {OUTPUTS:?}"
                )));
            }
        }
        let has = |n: &str| outputs.iter().any(|o| o == n);
        let ray_depth = match depth {
            "z" => false,
            "ray" => true,
            other => {
                return Err(PyValueError::new_err(format!(
                    "depth={other:?}: give \"z\" (along the view axis) or \"ray\" (distance from the eye)"
                )))
            }
        };
        let camera_normals = match normal_space {
            "world" => false,
            "camera" => true,
            other => {
                return Err(PyValueError::new_err(format!(
                    "normal_space={other:?}: give \"world\" or \"camera\""
                )))
            }
        };
        Ok(Options {
            wanted: Wanted {
                color: has("color"),
                hdr: has("hdr"),
                data: has("depth") || has("normal") || has("ids"),
            },
            names: outputs.to_vec(),
            ray_depth,
            camera_normals,
        })
    }

    /// The rendered arrays as numpy arrays, and the camera's intrinsics and pose.
    fn output(
        &self,
        py: Python<'_>,
        rendered: Rendered,
        scene: &pbr_gl::Scene,
        view: &View,
    ) -> PyResult<Output> {
        let s = &view.settings;
        let (w, h) = (s.width as usize, s.height as usize);
        let has = |n: &str| self.names.iter().any(|o| o == n);
        let k = view.camera.intrinsics_for(s.width, s.height);
        let color = rendered.color.filter(|_| has("color")).map(|img| {
            let a = Array3::from_shape_vec((h, w, 4), img.into_raw()).expect("sized");
            a.into_pyarray(py).into_any().unbind()
        });
        let hdr = rendered.hdr.map(|img| {
            let rgb: Vec<f32> = img
                .pixels()
                .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
                .collect();
            let a = Array3::from_shape_vec((h, w, 3), rgb).expect("sized");
            a.into_pyarray(py).into_any().unbind()
        });
        let (mut depth, mut normal, mut ids) = (None, None, None);
        if let Some(data) = rendered.data {
            if has("depth") {
                let mut d = data.depth;
                if self.ray_depth {
                    to_ray_distance(&mut d, &view.camera, &k, w)?;
                }
                let a = Array2::from_shape_vec((h, w), d).expect("sized");
                depth = Some(a.into_pyarray(py).into_any().unbind());
            }
            if has("normal") {
                let rotate = glam::Mat3::from_mat4(view.camera.camera_to_world()).transpose();
                let n: Vec<f32> = data
                    .normal
                    .iter()
                    .flat_map(|n| match self.camera_normals {
                        true => (rotate * glam::Vec3::from_array(*n)).to_array(),
                        false => *n,
                    })
                    .collect();
                let a = Array3::from_shape_vec((h, w, 3), n).expect("sized");
                normal = Some(a.into_pyarray(py).into_any().unbind());
            }
            if has("ids") {
                let a = Array2::from_shape_vec((h, w), data.ids).expect("sized");
                ids = Some(a.into_pyarray(py).into_any().unbind());
            }
        }
        let id_table = PyDict::new(py);
        for (i, o) in scene.objects.iter().enumerate() {
            id_table.set_item(i + 1, &o.name)?;
        }
        let camera = Camera { inner: view.camera };
        let intrinsics = camera
            .intrinsics_array(py, s.width, s.height)
            .into_any()
            .unbind();
        let pose = camera.pose_array(py).into_any().unbind();
        Ok(Output {
            width: s.width,
            height: s.height,
            color,
            hdr,
            depth,
            normal,
            ids,
            id_table: id_table.unbind(),
            intrinsics,
            pose,
        })
    }
}

/// Depth along the view axis → distance from the eye, through each pixel's centre's ray.
fn to_ray_distance(
    depth: &mut [f32],
    camera: &pbr_gl::Camera,
    k: &pbr_gl::scene::Intrinsics,
    width: usize,
) -> PyResult<()> {
    if camera.ortho_half_height.is_some() {
        return Err(PyValueError::new_err(
            "depth=\"ray\" needs a perspective camera: an orthographic camera's rays are parallel (use depth=\"z\")",
        ));
    }
    for (i, d) in depth.iter_mut().enumerate() {
        let (u, v) = ((i % width) as f32, (i / width) as f32);
        let (x, y) = ((u - k.cx) / k.fx, (v - k.cy) / k.fy);
        *d *= (x * x + y * y + 1.0).sqrt();
    }
    Ok(())
}
