//! The peer benchmark: a pbr-gl scene file drawn by three-d 0.19, the Rust/glow renderer a user
//! would pick instead of pbr-gl, so that anyone can rerun the comparison of docs/performance.md.
//!
//! The scene is loaded by pbr-gl's own loader (same meshes, constant materials, camera), and
//! its lights are those `pbr-gl bench --lights N` places (the scene's orbiting rig at time 0).
//! three-d's shadowed lights are spot lights, so each light is a spot light at the same place,
//! aimed at the scene's centre, its cone just wide enough to hold the scene's bounding sphere
//! (`pbr-gl bench --spots` draws the same spot lights),
//! with the same inverse-square fall-off and a shadow map of the scene's size. It draws
//! forward (`PhysicalMaterial`, Cook-Torrance), headless: pbr-gl's EGL context on Mesa's
//! software device, three-d on top through its own glow — no window, no X server.
//!
//! A frame is every light's shadow map rendered again (as pbr-gl's headless frame does), the
//! scene drawn into an offscreen 8-bit target, and `glFinish`; timed by the wall clock.
//!
//! With `--interleave`, pbr-gl's default frame (the one `pbr-gl bench --spots` times: drawn for
//! its 8-bit image, fused where it can be, waited for once) is drawn after each of three-d's,
//! on a context of its own, and the table gives both and their ratio frame pair by frame
//! pair: on a shared machine whose load moves by 1.5x within minutes, frames a few hundred
//! milliseconds apart see the same load, where separate runs do not.
//!
//! `cargo run --release --manifest-path benches/peer-threed/Cargo.toml -- SCENE.toml
//!  [--lights 1,5,10,20] [--size 1024] [--frames 10] [--warmup 3] [--shot last-frame.png]
//!  [--interleave]`

use anyhow::{bail, Context as _, Result};
use glow::HasContext;
use std::sync::Arc;
use std::time::Instant;
use three_d::{
    vec3, AmbientLight, Attenuation, ClearState, Context, CpuMaterial, CpuMesh, DepthTexture2D, Gm,
    Indices, Interpolation, Mat4, Mesh, PhysicalMaterial, Positions, RenderTarget, SpotLight,
    Srgba, Texture2D, Viewport, Wrapping,
};

struct Args {
    scene: std::path::PathBuf,
    lights: Vec<u32>,
    size: u32,
    frames: usize,
    warmup: usize,
    shot: Option<std::path::PathBuf>,
    interleave: bool,
}

fn args() -> Result<Args> {
    let mut a = Args {
        scene: std::path::PathBuf::new(),
        lights: vec![1, 5, 10, 20],
        size: 1024,
        frames: 10,
        warmup: 3,
        shot: None,
        interleave: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut value = || it.next().with_context(|| format!("{arg} needs a value"));
        match arg.as_str() {
            "--lights" => {
                a.lights = value()?
                    .split(',')
                    .map(|n| n.trim().parse().context("--lights: a list like 1,5,10"))
                    .collect::<Result<_>>()?
            }
            "--size" => a.size = value()?.parse().context("--size: a number of pixels")?,
            "--frames" => a.frames = value()?.parse().context("--frames: a count")?,
            "--warmup" => a.warmup = value()?.parse().context("--warmup: a count")?,
            "--shot" => a.shot = Some(value()?.into()),
            "--interleave" => a.interleave = true,
            _ if arg.starts_with("--") => bail!("unknown option {arg}"),
            _ => a.scene = arg.into(),
        }
    }
    if a.scene.as_os_str().is_empty() {
        bail!("give a scene file: peer-threed SCENE.toml [--lights 1,5,10,20] [--size 1024] [--frames 10] [--warmup 3] [--interleave]");
    }
    if a.frames == 0 || a.lights.contains(&0) {
        bail!("--frames and every --lights count must be at least 1");
    }
    Ok(a)
}

/// A linear colour as the sRGB-encoded bytes three-d's materials take (it decodes them).
fn srgba(c: [f32; 3]) -> Srgba {
    let e =
        |v: f32| (pbr_gl::color::linear_to_srgb(v.clamp(0.0, 1.0) as f64) * 255.0).round() as u8;
    Srgba::new(e(c[0]), e(c[1]), e(c[2]), 255)
}

fn v3(v: glam::Vec3) -> three_d::Vec3 {
    vec3(v.x, v.y, v.z)
}

/// The scene's objects as three-d meshes with its constant materials.
fn objects(context: &Context, scene: &pbr_gl::Scene) -> Result<Vec<Gm<Mesh, PhysicalMaterial>>> {
    use pbr_gl::scene::{ColorMap, ScalarMap};
    let mut out = Vec::new();
    for o in &scene.objects {
        let m = &o.material;
        let (
            ColorMap::Constant(albedo),
            ScalarMap::Constant(metallic),
            ScalarMap::Constant(roughness),
        ) = (&m.albedo, &m.metalness, &m.roughness)
        else {
            bail!(
                "object {:?}: the peer benchmark takes constant materials only",
                o.name
            );
        };
        let mesh = &o.mesh;
        let cpu = CpuMesh {
            positions: Positions::F32(
                mesh.positions
                    .iter()
                    .map(|p| vec3(p[0], p[1], p[2]))
                    .collect(),
            ),
            indices: Indices::U32(mesh.indices.clone()),
            normals: Some(
                mesh.normals
                    .iter()
                    .map(|n| vec3(n[0], n[1], n[2]))
                    .collect(),
            ),
            uvs: Some(mesh.uvs.iter().map(|t| three_d::vec2(t[0], t[1])).collect()),
            ..Default::default()
        };
        let mut gpu = Mesh::new(context, &cpu);
        let cols = o.model_matrix().to_cols_array_2d();
        gpu.set_transformation(Mat4::from(cols));
        let material = CpuMaterial {
            albedo: srgba(*albedo),
            metallic: *metallic,
            roughness: *roughness,
            ..Default::default()
        };
        out.push(Gm::new(
            gpu,
            PhysicalMaterial::new_opaque(context, &material),
        ));
    }
    Ok(out)
}

/// pbr-gl's lights for this count, as shadowed spot lights aimed at the scene's centre: the
/// lights of `pbr-gl bench --spots` (one definition, `pbr_gl::bench::view_with`).
fn lights(context: &Context, scene: &pbr_gl::Scene, n: u32, size: u32) -> Vec<SpotLight> {
    let view = pbr_gl::bench::view_with(scene, size, n, true);
    view.lights
        .iter()
        .map(|l| {
            let pbr_gl::scene::LightKind::Spot {
                direction,
                outer_deg,
                ..
            } = l.kind
            else {
                unreachable!("view_with(.., true) gives spot lights")
            };
            SpotLight::new(
                context,
                l.intensity,
                srgba(l.color.to_array()),
                v3(l.position),
                v3(direction),
                three_d::degrees(outer_deg),
                Attenuation {
                    constant: 0.0,
                    linear: 0.0,
                    quadratic: 1.0,
                },
            )
        })
        .collect()
}

/// Median, min, max.
fn stats(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    };
    (median, v[0], v[n - 1])
}

/// three-d's side: its context, the scene's objects, the camera and the targets of a frame.
struct ThreeD {
    context: Context,
    objects: Vec<Gm<Mesh, PhysicalMaterial>>,
    camera: three_d::Camera,
    ambient: AmbientLight,
    color: Texture2D,
    depth: DepthTexture2D,
    shadow_size: u32,
}

impl ThreeD {
    fn new(context: Context, scene: &pbr_gl::Scene, size: u32) -> Result<Self> {
        let objects = objects(&context, scene)?;
        let c = &scene.camera;
        let camera = three_d::Camera::new_perspective(
            Viewport::new_at_origo(size, size),
            v3(c.eye()),
            v3(c.target),
            vec3(0.0, 1.0, 0.0),
            three_d::degrees(c.fov_y_deg),
            c.near,
            c.far,
        );
        let ambient = AmbientLight::new(&context, 1.0, srgba(scene.render.ambient.to_array()));
        let color = Texture2D::new_empty::<[u8; 4]>(
            &context,
            size,
            size,
            Interpolation::Nearest,
            Interpolation::Nearest,
            None,
            Wrapping::ClampToEdge,
            Wrapping::ClampToEdge,
        );
        let depth = DepthTexture2D::new::<f32>(
            &context,
            size,
            size,
            Wrapping::ClampToEdge,
            Wrapping::ClampToEdge,
        );
        let shadow_size = scene.render.shadow.map_size;
        Ok(ThreeD {
            context,
            objects,
            camera,
            ambient,
            color,
            depth,
            shadow_size,
        })
    }

    fn target(&self) -> RenderTarget<'_> {
        RenderTarget::new(
            self.color.as_color_target(None),
            self.depth.as_depth_target(),
        )
    }

    /// One frame: every light's shadow map again, the scene drawn, `glFinish`; its ms.
    fn frame(&self, lights: &mut [SpotLight]) -> Result<f64> {
        let start = Instant::now();
        for l in lights.iter_mut() {
            l.generate_shadow_map(self.shadow_size, self.objects.iter().map(|o| &o.geometry))?;
        }
        let mut refs: Vec<&dyn three_d::Light> = vec![&self.ambient];
        refs.extend(lights.iter().map(|l| l as &dyn three_d::Light));
        self.target()
            .clear(ClearState::color_and_depth(0.0, 0.0, 0.0, 1.0, 1.0))
            .render(&self.camera, &self.objects, &refs);
        // SAFETY: a plain wait on the current context.
        unsafe { self.context.finish() };
        Ok(start.elapsed().as_secs_f64() * 1e3)
    }

    fn save(&self, path: &std::path::Path, size: u32) -> Result<()> {
        let pixels: Vec<[u8; 4]> = self.target().read_color();
        let image =
            image::RgbaImage::from_raw(size, size, pixels.concat()).context("the read-back")?;
        image
            .save(path)
            .with_context(|| format!("writing {}", path.display()))
    }
}

/// pbr-gl's side of an interleaved run: a renderer on a context of its own, the scene
/// uploaded with the settings of the view of `n` lights.
struct PbrGl {
    hr: pbr_gl::HeadlessRenderer,
    gpu: pbr_gl::GpuScene,
    view: pbr_gl::View,
}

impl PbrGl {
    fn new(hr: pbr_gl::HeadlessRenderer, scene: &pbr_gl::Scene, n: u32, size: u32) -> Result<Self> {
        let mut hr = hr; // its renderer() makes its context current
        let view = pbr_gl::bench::view_with(scene, size, n, true);
        let mut sized = scene.clone();
        sized.render = view.settings.clone();
        let gpu = hr.renderer().upload(&sized)?;
        Ok(PbrGl { hr, gpu, view })
    }

    /// The default frame as `pbr-gl bench --spots` times it; its ms. Makes its context current.
    fn frame(&mut self) -> Result<f64> {
        let r = self.hr.renderer();
        let start = Instant::now();
        r.draw_for_image(&self.gpu, &self.view, None)?;
        r.tonemap(&self.view.settings)?;
        pbr_gl::gl::finish(r.gl());
        Ok(start.elapsed().as_secs_f64() * 1e3)
    }

    /// Its frame as `pbr-gl render` writes it, beside three-d's shot (`NAME-pbr-gl.png`).
    fn save(&mut self, shot: &std::path::Path) -> Result<()> {
        let image = self.hr.renderer().render_image(&self.gpu, &self.view)?;
        let stem = shot.file_stem().unwrap_or_default().to_string_lossy();
        let path = shot.with_file_name(format!("{stem}-pbr-gl.png"));
        image
            .save(&path)
            .with_context(|| format!("writing {}", path.display()))
    }
}

fn main() -> Result<()> {
    let a = args()?;
    let scene = pbr_gl::Scene::load(&a.scene)?;
    let egl = pbr_gl::HeadlessContext::new(pbr_gl::DeviceChoice::Software)?;
    // SAFETY: the addresses come from the EGL context that is current on this thread, which
    // outlives every use of them (dropped last).
    let gl = unsafe { glow::Context::from_loader_function_cstr(|name| egl.proc_address(name)) };
    let size = a.size;
    let three = ThreeD::new(Context::from_gl_context(Arc::new(gl))?, &scene, size)?;
    let mut pbr = match a.interleave {
        true => Some(pbr_gl::HeadlessRenderer::new(
            pbr_gl::DeviceChoice::Software,
        )?),
        false => None,
    };
    egl.make_current()?;
    println!(
        "# three-d 0.19 forward, headless on {} ({}), {size}², shadow maps {}², {} frames after {} warm-up{}",
        egl.renderer,
        egl.device,
        three.shadow_size,
        a.frames,
        a.warmup,
        if a.interleave { ", each followed by pbr-gl's default frame on a context of its own" } else { "" }
    );
    match a.interleave {
        true => {
            println!("| lights | three-d forward | pbr-gl default | three-d / pbr-gl, medians | frame pairs' three-d / pbr-gl: median [min-max] |");
            println!("|---|---|---|---|---|");
        }
        false => {
            println!("| lights | three-d forward | first frame |");
            println!("|---|---|---|");
        }
    }
    for &n in &a.lights {
        // three-d's objects are made, and deleted, with its context current: the other
        // context's objects have the same names.
        egl.make_current()?;
        let mut lights = lights(&three.context, &scene, n, size);
        let mut side = match pbr.take() {
            Some(hr) => Some(PbrGl::new(hr, &scene, n, size)?),
            None => None,
        };
        let (mut times, mut theirs, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
        let mut first = 0.0;
        for i in 0..a.warmup + a.frames {
            egl.make_current()?;
            let ms = three.frame(&mut lights)?;
            if i == 0 {
                first = ms;
            }
            if let Some(path) = a.shot.as_ref().filter(|_| i + 1 == a.warmup + a.frames) {
                three.save(path, size)?;
            }
            let other = match side.as_mut() {
                Some(p) => Some(p.frame()?),
                None => None,
            };
            if let (Some(path), Some(p)) = (a.shot.as_ref(), side.as_mut()) {
                if i + 1 == a.warmup + a.frames {
                    p.save(path)?;
                }
            }
            if i >= a.warmup {
                times.push(ms);
                if let Some(o) = other {
                    theirs.push(o);
                    ratios.push(ms / o);
                }
            }
        }
        let (median, min, max) = stats(times);
        match side {
            Some(p) => {
                let (own, _, _) = stats(theirs);
                let (r, rmin, rmax) = stats(ratios);
                println!(
                    "| {n} | {median:.2} [{min:.2}-{max:.2}] | {own:.2} | {:.2} | {r:.2} [{rmin:.2}-{rmax:.2}] |",
                    median / own
                );
                pbr = Some(p.hr);
            }
            None => println!("| {n} | {median:.2} [{min:.2}-{max:.2}] | {first:.0} |"),
        }
        egl.make_current()?;
        drop(lights);
    }
    // pbr-gl's objects go with its context current, then three-d's with its own.
    drop(pbr);
    egl.make_current()?;
    Ok(())
}
