//! The view rays of a camera, as a full-screen draw that looks into the environment takes
//! them (environment.glsl's `environment_background`).

use glam::{DVec4, Mat4, Vec3};

/// The view rays of `view_projection`: `[A, B, C]` with the ray through ndc (x, y) — the far
/// plane's point there minus the near plane's, in the world — C + x A + y B. Exact for a
/// perspective camera (off-centre intrinsics too) and an orthographic one: the points of a
/// plane of constant ndc depth are affine in ndc. The shader takes them instead of inverting
/// the view-projection at each pixel (two matrix products and two divisions a pixel cost
/// llvmpipe 2.6% of the viewer look's frame, docs/performance.md).
pub fn view_rays(view_projection: &Mat4) -> [Vec3; 3] {
    let ray = through(view_projection);
    let c = ray(0.0, 0.0);
    [ray(1.0, 0.0) - c, ray(0.0, 1.0) - c, c].map(|v| v.as_vec3())
}

/// The ray through ndc (x, y) as the shader computed it before: far point minus near point.
fn through(view_projection: &Mat4) -> impl Fn(f64, f64) -> glam::DVec3 {
    let inverse = view_projection.as_dmat4().inverse();
    move |x, y| {
        let far = inverse * DVec4::new(x, y, 1.0, 1.0);
        let near = inverse * DVec4::new(x, y, -1.0, 1.0);
        far.truncate() / far.w - near.truncate() / near.w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Across the view, the rays' affine form points where the far point minus the near point
    /// does, for the orbit camera's perspective, an orthographic camera and a calibrated one
    /// with its principal point off the centre.
    #[test]
    fn the_affine_rays_are_the_inverse_projections_rays() {
        use crate::scene::{Camera, Intrinsics};
        let orbit = Camera {
            theta_deg: 30.0,
            phi_deg: 20.0,
            ..Camera::default()
        };
        let ortho = Camera {
            ortho_half_height: Some(2.0),
            ..orbit
        };
        let k = Intrinsics {
            fx: 300.0,
            fy: 320.0,
            cx: 140.0,
            cy: 100.0,
            width: 320,
            height: 240,
        };
        let calibrated =
            Camera::from_intrinsics(k, Mat4::from_translation(Vec3::new(0.5, 1.0, -4.0)));
        for camera in [orbit, ortho, calibrated] {
            let vp = camera.projection(4.0 / 3.0) * camera.view();
            let [a, b, c] = view_rays(&vp);
            let exact = through(&vp);
            for (x, y) in [
                (-1.0, -1.0),
                (1.0, 1.0),
                (0.3, -0.7),
                (-0.9, 0.4),
                (0.0, 0.0),
            ] {
                let affine = (c + a * x as f32 + b * y as f32).normalize();
                let want = exact(x, y).normalize().as_vec3();
                assert!(
                    affine.angle_between(want) < 1e-5,
                    "{camera:?} at ({x}, {y}): {affine} against {want}"
                );
            }
        }
    }
}
