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

/// How many pixels a side, 1 to 4, one texel of a background blurred at roughness `level` may
/// cover when it is drawn at a lower resolution than a `width` x `height` view seen through
/// `rays` ([`view_rays`]) and read back bilinearly: as many as keep a texel within a sixteenth
/// of the blur's width (α = level², in radians), so that interpolating it stays far below an
/// 8-bit step. Bounded by the widest angle between two neighbouring pixels' rays, which is
/// at most a pixel's ndc step along A or B over the distance from the eye to the rays' plane;
/// an orthographic view (A = B = 0) sees one colour and may take 4. 1: each pixel its own.
pub fn background_upsampling(level: f32, rays: &[Vec3; 3], (width, height): (u32, u32)) -> u32 {
    let [a, b, c] = rays.map(|v| v.as_dvec3());
    let normal = a.cross(b);
    let pixel = match normal.length_squared() > 0.0 {
        true => {
            let step = (a.length() * 2.0 / width as f64).max(b.length() * 2.0 / height as f64);
            step / c.dot(normal.normalize()).abs()
        }
        false => 0.0,
    };
    let texels = (level as f64).powi(2) / (16.0 * pixel);
    match texels.is_nan() {
        true => 1,
        false => texels.floor().clamp(1.0, 4.0) as u32,
    }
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

    /// A 45° view: a 64² image's pixels are too wide for the blur of 0.4 (α 0.16) to be drawn
    /// coarser, a 256² one's may take 3, a 1024² one's the most, 4 (the widest angle between
    /// pixels, at the centre, is 2 tan(22.5°) / n); a sharp map (level 0) none; an
    /// orthographic view 4 (one colour everywhere).
    #[test]
    fn the_background_is_drawn_coarser_where_its_blur_is_many_pixels_wide() {
        use crate::scene::Camera;
        let orbit = Camera {
            theta_deg: 30.0,
            phi_deg: 20.0,
            fov_y_deg: 45.0,
            ..Camera::default()
        };
        let rays = view_rays(&(orbit.projection(1.0) * orbit.view()));
        let k = |n: u32| background_upsampling(0.4, &rays, (n, n));
        assert_eq!([k(64), k(256), k(300), k(1024)], [1, 3, 3, 4]);
        assert_eq!(background_upsampling(0.0, &rays, (1024, 1024)), 1);
        let ortho = Camera {
            ortho_half_height: Some(2.0),
            ..orbit
        };
        let rays = view_rays(&(ortho.projection(1.0) * ortho.view()));
        assert_eq!(background_upsampling(0.4, &rays, (64, 64)), 4);
    }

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
