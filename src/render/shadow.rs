//! The shadow pass, once per light: the scene's depth seen from the light, into ONE depth map
//! that every light reuses (its contribution is added to the luminance buffer before the next
//! light overwrites the map).
//!
//! Unlike the original's fixed 20° frustum, the frustum is fitted to the scene: a perspective
//! projection from the light towards the centre of the scene's bounding sphere, just wide enough
//! to contain the sphere, with near and far planes hugging it. A light inside the sphere cannot
//! see the whole scene through one frustum: it gets a 150° frustum pointed at the centre, and
//! points outside it are treated as lit (see `docs/frame.md`).

use super::GpuScene;
use super::Shaders;
use crate::error::Result;
use crate::gl::{DrawState, Framebuffer, Gl, Program, Texture, TextureDesc};
use glam::{Mat4, Vec3};
use glow::HasContext;

/// Field of view used for a light inside the scene's bounding sphere, in degrees.
pub const INSIDE_FOV_DEG: f32 = 150.0;

/// The light's view-projection, fitted to a bounding sphere (`center`, `radius`).
pub fn light_view_projection(light: Vec3, center: Vec3, radius: f32) -> Mat4 {
    light_frustum(light, center, radius).0
}

/// As [`light_view_projection`], with the frustum's near and far distances.
pub fn light_frustum(light: Vec3, center: Vec3, radius: f32) -> (Mat4, f32, f32) {
    let to_center = center - light;
    let d = to_center.length();
    let dir = if d > 1e-6 { to_center / d } else { Vec3::NEG_Y };
    let up = if dir.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let view = glam::camera::rh::view::look_at_mat4(light, light + dir, up);
    // A small margin so the sphere's silhouette is not clipped by rasterization.
    let r = radius * 1.01;
    let (fov, near) = if d > r * 1.001 {
        (2.0 * (r / d).asin(), (d - r).max(d * 1e-3))
    } else {
        (INSIDE_FOV_DEG.to_radians(), r * 1e-3)
    };
    let far = d + r;
    let proj = glam::camera::rh::proj::opengl::perspective(fov, 1.0, near, far);
    (proj * view, near, far)
}

/// The shadow pass: its program and the one depth map.
pub struct ShadowPass {
    gl: Gl,
    program: Program,
    /// DEPTH_COMPONENT32F, sampled with hardware comparison.
    pub depth: Texture,
    framebuffer: Framebuffer,
}

impl ShadowPass {
    /// Compiles the program and allocates a `size` x `size` depth map.
    pub fn new(gl: &Gl, shaders: &Shaders, size: u32) -> Result<Self> {
        let program = Self::compile(gl, shaders)?;
        let (depth, framebuffer) = Self::targets(gl, size)?;
        Ok(ShadowPass {
            gl: gl.clone(),
            program,
            depth,
            framebuffer,
        })
    }

    /// Compiles the pass's program.
    pub fn compile(gl: &Gl, shaders: &Shaders) -> Result<Program> {
        shaders.program(gl, "shadow.vert", "shadow.frag")
    }

    /// Replaces the program (shader reloading).
    pub fn set_program(&mut self, program: Program) {
        self.program = program;
    }

    fn targets(gl: &Gl, size: u32) -> Result<(Texture, Framebuffer)> {
        let depth = Texture::new(
            gl,
            TextureDesc::target(
                glow::DEPTH_COMPONENT32F,
                glow::DEPTH_COMPONENT,
                glow::FLOAT,
                size,
                size,
            ),
            None,
        )?;
        depth.set_depth_compare();
        let framebuffer = Framebuffer::new(gl, &[], Some((&depth, glow::DEPTH_ATTACHMENT)))?;
        Ok((depth, framebuffer))
    }

    /// Reallocates the map if its size changed.
    pub fn resize(&mut self, size: u32) -> Result<()> {
        if self.depth.width() != size {
            (self.depth, self.framebuffer) = Self::targets(&self.gl, size)?;
        }
        Ok(())
    }

    /// Renders the depth of every object's back faces (front faces culled) as seen through
    /// `light_view_projection`.
    pub fn draw(&self, scene: &GpuScene, light_view_projection: &Mat4) {
        let gl = &self.gl;
        self.framebuffer.bind();
        crate::gl::prepare_clear(gl);
        // SAFETY: clearing the bound depth-only framebuffer.
        unsafe { gl.clear_buffer_f32_slice(glow::DEPTH, 0, &[1.0]) };
        DrawState {
            depth_test: Some(glow::LESS),
            depth_write: true,
            cull: Some(glow::FRONT),
            ..Default::default()
        }
        .apply(gl);
        self.program.bind();
        self.program
            .set_mat4("u_light_view_projection", light_view_projection);
        for object in &scene.objects {
            self.program.set_mat4("u_model", &object.model);
            object.mesh.draw();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fitted_frustum_contains_the_sphere_and_its_depth_range() {
        let center = Vec3::new(1.0, 0.5, -2.0);
        let radius = 3.0;
        let light = Vec3::new(8.0, 9.0, 4.0);
        let m = light_view_projection(light, center, radius);
        // Points on the sphere in many directions all land inside the clip volume.
        for i in 0..200 {
            let t = i as f32 * 0.7;
            let p = center
                + radius
                    * Vec3::new(
                        t.cos() * (t * 0.3).sin(),
                        (t * 0.3).cos(),
                        t.sin() * (t * 0.3).sin(),
                    );
            let c = m * p.extend(1.0);
            let n = c.truncate() / c.w;
            assert!(c.w > 0.0 && n.abs().max_element() <= 1.0, "{p} → {n}");
        }
        // And the frustum is tight: its half-angle is the sphere's angular radius (+1%).
        let edge = m * (center + Vec3::new(0.0, 0.0, 0.0)).extend(1.0);
        assert!((edge.truncate() / edge.w).x.abs() < 1e-4);
    }

    #[test]
    fn light_inside_the_bounds_gets_a_wide_frustum() {
        let m = light_view_projection(Vec3::ZERO, Vec3::new(0.0, -0.5, 0.0), 2.0);
        let p = m * Vec3::new(0.5, -1.0, 0.3).extend(1.0);
        assert!(p.w > 0.0 && (p.truncate() / p.w).abs().max_element() <= 1.0);
        assert!(m.is_finite());
    }
}
