//! The objects' own triangles (gbuffer.vert's inputs), as the G-buffer, forward and data
//! passes draw them: in groups of a program each, front to back.

use super::GpuScene;
use crate::error::Result;
use crate::gl::DrawState;

/// Draws every object's own triangles with the bound `program` (which takes gbuffer.vert's
/// inputs): depth-tested LEQUAL and written, each with its winding and culling, its model
/// matrices, normal map, maps and coverage bound by the names gbuffer.vert, gbuffer.glsl and
/// coverage.glsl read them by. `each(i, state)` sets what a pass draws object `i` with beyond
/// that (its stencil tag, its id) before the state is applied, or says to leave it out.
///
/// The objects are drawn front to back as seen from `eye` ([`front_to_back`]), so that fewer
/// hidden fragments are shaded: llvmpipe tests depth before a shader that cannot discard.
pub fn draw_meshes(
    gl: &glow::Context,
    scene: &GpuScene,
    eye: glam::Vec3,
    program: &crate::gl::Program,
    base: DrawState,
    mut each: impl FnMut(usize, &mut DrawState) -> bool,
) {
    for i in front_to_back(scene, eye) {
        let object = &scene.objects[i];
        let mut state = DrawState {
            depth_test: crate::gl::DepthTest::LessEqual,
            depth_write: true,
            front_face: object.front_face,
            cull: object.cull(),
            ..base
        };
        if !each(i, &mut state) {
            continue;
        }
        state.apply(gl);
        program.set_mat4("u_model", &object.model);
        program.set_mat3("u_normal_matrix", &object.normal_matrix);
        object.bind_normal(program);
        object.bind_maps(program);
        object.bind_alpha(program);
        object.mesh.draw();
    }
}

/// Which of a group's scalar maps are images ([`MeshGroup::scalar_maps`], gbuffer.glsl); the
/// others are not sampled. The forward frame's.
pub const SCALAR_MAPS: crate::render::Define = crate::render::Define {
    name: "SCALAR_MAPS",
    values: &[0, 1, 2, 3],
};

/// One group of [`by_mesh_group`]: the objects drawn with one program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshGroup {
    /// Alpha-tested (`COVERAGE 1`).
    pub cut: bool,
    /// Samples image maps (`MATERIAL 1`), else its material is its factors (`MATERIAL 0`).
    pub sampled: bool,
    /// Which of its scalar maps are images ([`crate::render::GpuObject::scalar_maps`]) where
    /// the groups are split by them (the forward frame's `SCALAR_MAPS`), else 0.
    pub scalar_maps: u8,
}

/// Draws the objects' own triangles in groups, a program each: opaque objects first, with a
/// program that cannot discard (`COVERAGE 0`: llvmpipe then tests depth before shading; in a
/// shader that may discard it tests after), then the alpha-tested ones; in each, constant
/// materials (`MATERIAL 0`) before those that sample image maps, and with `by_scalar_maps`
/// those by which of their scalar maps are images (each group is drawn front to back, so a
/// program that does not need the split does not ask for it). `draw(group, in_group)` draws
/// one group, whose objects `in_group(i)` tells; only groups with objects are drawn.
pub fn by_mesh_group(
    scene: &GpuScene,
    by_scalar_maps: bool,
    mut draw: impl FnMut(MeshGroup, &dyn Fn(usize) -> bool) -> Result<()>,
) -> Result<()> {
    let group = |i: usize| {
        let o = &scene.objects[i];
        MeshGroup {
            cut: o.alpha_cutoff > 0.0,
            sampled: o.maps,
            scalar_maps: if o.maps && by_scalar_maps {
                o.scalar_maps
            } else {
                0
            },
        }
    };
    // Which of the 16 groups have objects, a bit each in drawing order: no allocation a frame.
    let bit = |g: MeshGroup| {
        1u16 << (u8::from(g.cut) << 3 | u8::from(g.sampled) << 2 | g.scalar_maps & 3)
    };
    let present = (0..scene.objects.len()).fold(0u16, |m, i| m | bit(group(i)));
    for index in (0..16u8).filter(|k| present & 1 << k != 0) {
        let g = MeshGroup {
            cut: index & 8 != 0,
            sampled: index & 4 != 0,
            scalar_maps: index & 3,
        };
        draw(g, &|i| group(i) == g)?;
    }
    Ok(())
}

/// The objects' indices in the order to draw them from `eye`: by the distance to the corner of
/// each one's bounds farthest from the eye, nearest first, ties in the scene's order. The far
/// corner, not the centre: a floor or a room around the other objects — whose centre may be
/// nearer than theirs — comes after what stands on it or in it. Which fragment a pixel keeps
/// does not depend on the order (depth-tested, nearest kept), except between surfaces at the
/// very same depth.
pub fn front_to_back(scene: &GpuScene, eye: glam::Vec3) -> Vec<usize> {
    order_by_far_corner(scene.objects.len(), |i| scene.objects[i].bounds, eye)
}

/// [`front_to_back`]'s order for `n` objects, object `i`'s world bounds (min, max) `bounds(i)`.
fn order_by_far_corner(
    n: usize,
    bounds: impl Fn(usize) -> (glam::Vec3, glam::Vec3),
    eye: glam::Vec3,
) -> Vec<usize> {
    let far = |i: usize| {
        let (lo, hi) = bounds(i);
        let corner = glam::Vec3::select((eye - lo).abs().cmpgt((eye - hi).abs()), lo, hi);
        corner.distance_squared(eye)
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| far(a).total_cmp(&far(b)));
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn a_floor_is_drawn_after_what_stands_on_it() {
        // The peer scene: a 10 × 10 floor (its centre nearer the eye than the far spheres'),
        // five unit spheres in a row on it, the camera above and in front.
        let eye = Vec3::new(0.0, 4.0, 7.5);
        let floor = (Vec3::new(-5.0, 0.0, -5.0), Vec3::new(5.0, 0.0, 5.0));
        let sphere = |x: f32| (Vec3::new(x - 0.5, 0.0, -0.5), Vec3::new(x + 0.5, 1.0, 0.5));
        let bounds = [
            floor,
            sphere(-2.2),
            sphere(-1.1),
            sphere(0.0),
            sphere(1.1),
            sphere(2.2),
        ];
        let order = order_by_far_corner(bounds.len(), |i| bounds[i], eye);
        assert_eq!(order.last(), Some(&0), "{order:?}");
        // The middle sphere is the nearest; equal distances keep the scene's order.
        assert_eq!(order, [3, 2, 4, 1, 5, 0]);
    }

    #[test]
    fn nearer_objects_come_first_along_a_line() {
        let unit = |z: f32| (Vec3::new(-0.5, -0.5, z - 0.5), Vec3::new(0.5, 0.5, z + 0.5));
        let bounds = [unit(-10.0), unit(-2.0), unit(-6.0)];
        assert_eq!(order_by_far_corner(3, |i| bounds[i], Vec3::ZERO), [1, 2, 0]);
        assert_eq!(
            order_by_far_corner(3, |i| bounds[i], Vec3::new(0.0, 0.0, -20.0)),
            [0, 2, 1]
        );
    }
}
