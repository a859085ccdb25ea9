//! The camera: the file's `[camera]`, or one framing the scene.

use super::super::{Camera, Intrinsics, Look, Scene};
use super::assets::Ctx;
use super::schema::*;
use crate::error::Result;
use glam::{Mat4, Vec3};

/// The camera `[camera]` describes (the original's where it says nothing), checked: a finite
/// eye and target apart from each other, 0 < fov_y < 170, near < far, |phi| ≤ 90, and not both
/// `eye` and `orbit`.
pub(super) fn camera(
    ctx: &Ctx,
    file: Option<&CameraFile>,
    look: Look,
    size: (u32, u32),
) -> Result<Camera> {
    let (theta_deg, phi_deg) = look.orbit();
    let mut camera = Camera {
        theta_deg,
        phi_deg,
        ..Camera::default()
    };
    let Some(c) = file else {
        return Ok(camera);
    };
    if let (Some(e), Some(_)) = (&c.eye, &c.orbit) {
        return Err(ctx.err_at(
            e.span(),
            "`eye` and `orbit` both place the camera: give one of them",
        ));
    }
    if let Some(v) = &c.target {
        camera.target = v.get_ref().vec3();
    }
    if let Some(v) = &c.fov_y {
        if v.get_ref().0 >= 170.0 {
            return Err(ctx.err_at(
                v.span(),
                format!(
                    "`fov_y` {}: give a field of view below 170 degrees",
                    v.get_ref().0
                ),
            ));
        }
        camera.fov_y_deg = v.get_ref().0;
    }
    if let Some(v) = &c.near {
        camera.near = v.get_ref().0;
    }
    if let Some(v) = &c.far {
        camera.far = v.get_ref().0;
    }
    if camera.near >= camera.far {
        let span = c
            .far
            .as_ref()
            .or(c.near.as_ref())
            .map_or(0..0, |v| v.span());
        return Err(ctx.err_at(
            span,
            format!(
                "`near` {} must be less than `far` {}",
                camera.near, camera.far
            ),
        ));
    }
    if let Some(o) = &c.orbit {
        let o = o.get_ref();
        camera.theta_deg = o.theta.as_ref().map_or(camera.theta_deg, |v| v.0);
        if let Some(phi) = &o.phi {
            if phi.get_ref().0.abs() > 90.0 {
                return Err(ctx.err_at(
                    phi.span(),
                    format!(
                        "`phi` {}: the elevation is within ±90 degrees",
                        phi.get_ref().0
                    ),
                ));
            }
            camera.phi_deg = phi.get_ref().0;
        }
        if let Some(d) = &o.distance {
            camera.distance = d.0;
        }
    }
    if let Some(e) = &c.eye {
        let eye = e.get_ref().vec3();
        if (eye - camera.target).length() < 1e-6 {
            return Err(ctx.err_at(
                e.span(),
                "`eye` is at `target`: the camera would look nowhere",
            ));
        }
        camera.set_eye(eye);
    }
    calibrated(ctx, c, camera, size)
}

/// `intrinsics` (in pixels of the `[render]` image) and `pose` (camera-to-world, OpenCV's
/// axes, rows as written), when given: a calibrated camera; the pose replaces `eye`, `target`
/// and `orbit`.
fn calibrated(ctx: &Ctx, c: &CameraFile, mut camera: Camera, (w, h): (u32, u32)) -> Result<Camera> {
    if let Some(k) = &c.intrinsics {
        let k = k.get_ref();
        camera.intrinsics = Some(Intrinsics {
            fx: k.fx.0,
            fy: k.fy.0,
            cx: k.cx.0,
            cy: k.cy.0,
            width: w,
            height: h,
        });
    }
    let Some(p) = &c.pose else {
        return Ok(camera);
    };
    if c.eye.is_some() || c.target.is_some() || c.orbit.is_some() {
        return Err(ctx.err_at(
            p.span(),
            "`pose` places the camera: leave out `eye`, `target` and `orbit`",
        ));
    }
    let rows = p.get_ref();
    let m = Mat4::from_cols_array_2d(&rows.map(|r| r.map(|v| v as f32))).transpose();
    if !crate::scene::camera::is_rigid(&m) {
        return Err(ctx.err_at(
            p.span(),
            "`pose` must be a rigid camera-to-world matrix: a rotation (orthonormal, \
             determinant 1) and a translation, last row [0, 0, 0, 1]",
        ));
    }
    let k = camera.intrinsics_for(w, h);
    let placed = Camera::from_intrinsics(k, m);
    Ok(Camera {
        intrinsics: camera.intrinsics,
        near: camera.near,
        far: camera.far,
        fov_y_deg: camera.fov_y_deg,
        ..placed
    })
}

/// Whether the file leaves the camera's distance open (no `eye`, no orbit `distance`).
pub(super) fn needs_framing(file: Option<&CameraFile>) -> bool {
    file.is_none_or(|c| {
        c.eye.is_none()
            && c.pose.is_none()
            && c.orbit
                .as_ref()
                .is_none_or(|o| o.get_ref().distance.is_none())
    })
}

/// Frames the whole scene: the distance at which its bounds fill the view, looking at its
/// centre when `fit_target`.
pub(crate) fn frame_scene(scene: &mut Scene, fit_target: bool) {
    let (lo, hi) = scene.bounds();
    if fit_target {
        scene.camera.target = (lo + hi) / 2.0;
    }
    let t = scene.camera.target;
    let radius = [lo, hi]
        .iter()
        .flat_map(|a| [lo, hi].map(move |b| (a, b)))
        .flat_map(|(a, b)| [lo, hi].map(move |c| Vec3::new(a.x, b.y, c.z)))
        .map(|corner| (corner - t).length())
        .fold(0.0f32, f32::max);
    // Every vertex at one point: frame a unit around it (a distance of 0 sees nothing).
    let radius = if radius > 1e-6 * (1.0 + t.length()) {
        radius
    } else {
        log::warn!("the scene's objects all lie at one point ({t}); framed as if 1 across");
        0.5
    };
    let aspect = scene.render.width as f32 / scene.render.height as f32;
    scene.camera.distance = scene.camera.framing_distance(radius, aspect);
    scene.camera.far = scene.camera.far.max(scene.camera.distance + 2.0 * radius);
    scene.camera.near = scene.camera.near.min(scene.camera.distance * 0.05);
}
