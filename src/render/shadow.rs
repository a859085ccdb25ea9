//! The shadow pass, once per light: the scene's depth seen from the light, into ONE map that
//! every light reuses (its contribution is added to the luminance buffer before the next light
//! overwrites the map) — a 2D map, or for a point light that cannot see the whole scene through
//! one frustum, one cube map of six faces.
//!
//! Unlike the original's fixed 20° frustum, every projection is fitted to the scene's bounding
//! sphere (see [`plan`] and `docs/shadows.md`).

use super::{GpuScene, Pass, PassInfo, Programs, Shader, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{Clear, Cull, DepthTest, DrawState, Framebuffer, Gl, Program, Texture};
use crate::scene::{Light, LightKind, ShadowCull, ShadowSettings};
use glam::{Mat4, Vec3};
use std::collections::HashMap;

/// Widest field of view a point light's single 2D map may have; wider needs the cube map.
pub const MAX_2D_FOV_DEG: f32 = 120.0;

/// How one light's shadows are made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadowProjection {
    /// No shadows (the light has `shadow = false`).
    None,
    /// One 2D map through `view_projection` (perspective or orthographic).
    Map {
        /// World → clip.
        view_projection: Mat4,
        /// Near plane distance (for showing the map).
        near: f32,
        /// Far plane distance.
        far: f32,
    },
    /// A cube map around `position`, holding distance / `far` in every direction.
    Cube {
        /// The light.
        position: Vec3,
        /// Near plane of each face.
        near: f32,
        /// Distances are stored divided by this.
        far: f32,
    },
}

fn look(from: Vec3, dir: Vec3) -> Mat4 {
    let up = if dir.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    glam::camera::rh::view::look_at_mat4(from, from + dir, up)
}

fn perspective(fov: f32, near: f32, far: f32) -> Mat4 {
    glam::camera::rh::proj::opengl::perspective(fov, 1.0, near, far)
}

/// Chooses the shadow projection of `light` for a scene in the sphere (`center`, `radius`):
/// - point, outside the sphere, seeing it within [`MAX_2D_FOV_DEG`]: one 2D perspective map
///   whose cone just contains the sphere, near and far hugging it (the paper's single map);
/// - point, otherwise (inside or close): the cube map;
/// - spot: a perspective map matching the outer cone, near and far fitted to the sphere;
/// - directional: an orthographic map covering the sphere.
pub fn plan(light: &Light, center: Vec3, radius: f32) -> ShadowProjection {
    if !light.shadow {
        return ShadowProjection::None;
    }
    // A small margin so the sphere's silhouette is not clipped by rasterization.
    let r = radius * 1.01;
    let to_center = center - light.position;
    let d = to_center.length();
    match light.kind {
        LightKind::Point => {
            let fov = if d > r {
                2.0 * (r / d).asin()
            } else {
                std::f32::consts::PI
            };
            if fov <= MAX_2D_FOV_DEG.to_radians() {
                let (near, far) = ((d - r).max(d * 1e-3), d + r);
                ShadowProjection::Map {
                    view_projection: perspective(fov, near, far)
                        * look(light.position, to_center / d),
                    near,
                    far,
                }
            } else {
                ShadowProjection::Cube {
                    position: light.position,
                    near: (r * 1e-3).max((d - r).max(0.0) * 0.5),
                    far: d + r,
                }
            }
        }
        LightKind::Spot {
            direction,
            outer_deg,
            ..
        } => {
            let along = to_center.dot(direction);
            let near = (along - r).max(r * 1e-3);
            let far = (d + r).max(near * 2.0);
            let fov = (2.0 * outer_deg * 1.02).min(170.0).to_radians();
            ShadowProjection::Map {
                view_projection: perspective(fov, near, far) * look(light.position, direction),
                near,
                far,
            }
        }
        LightKind::Directional { direction } => {
            let eye = center - direction * (2.0 * r);
            let proj = glam::camera::rh::proj::opengl::orthographic(-r, r, -r, r, r, 3.0 * r);
            ShadowProjection::Map {
                view_projection: proj * look(eye, direction),
                near: r,
                far: 3.0 * r,
            }
        }
    }
}

/// The six view-projections of a cube map around `p` (faces +X, −X, +Y, −Y, +Z, −Z, with
/// OpenGL's cube-map orientation conventions).
pub fn cube_faces(p: Vec3, near: f32, far: f32) -> [Mat4; 6] {
    let proj = perspective(std::f32::consts::FRAC_PI_2, near, far);
    let face = |dir: Vec3, up: Vec3| proj * glam::camera::rh::view::look_at_mat4(p, p + dir, up);
    [
        face(Vec3::X, Vec3::NEG_Y),
        face(Vec3::NEG_X, Vec3::NEG_Y),
        face(Vec3::Y, Vec3::Z),
        face(Vec3::NEG_Y, Vec3::NEG_Z),
        face(Vec3::Z, Vec3::NEG_Y),
        face(Vec3::NEG_Z, Vec3::NEG_Y),
    ]
}

/// Whether the box `(lo, hi)` may be seen through `view_projection`: false only when all its
/// corners lie beyond one of the six clip planes (a conservative test).
pub fn in_frustum(view_projection: &Mat4, (lo, hi): (Vec3, Vec3)) -> bool {
    let corners: Vec<glam::Vec4> = (0..8)
        .map(|i| {
            let c = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            *view_projection * c.extend(1.0)
        })
        .collect();
    for axis in 0..3 {
        if corners.iter().all(|c| c[axis] > c.w) || corners.iter().all(|c| c[axis] < -c.w) {
            return false;
        }
    }
    true
}

struct MapCube {
    depth: Texture,
    faces: Vec<Framebuffer>,
}

/// 2D maps as layers of one depth array texture.
struct MapArray {
    size: u32,
    depth: Texture,
    layers: Vec<Framebuffer>,
}

impl MapArray {
    fn new(gl: &Gl, size: u32, layers: u32) -> Result<Self> {
        let layers = layers.max(1);
        let depth = Texture::new_depth_array(gl, size, layers)?;
        let fbs = (0..layers)
            .map(|l| Framebuffer::array_layer(gl, &depth, l))
            .collect::<Result<Vec<_>>>()?;
        Ok(MapArray {
            size,
            depth,
            layers: fbs,
        })
    }
}

/// Where a light's shadow map is, for the lighting pass to bind.
#[derive(Clone, Copy)]
pub enum ShadowMap<'a> {
    /// The light casts no shadow.
    None,
    /// Layer `.1` of the depth array `.0`.
    Layer(&'a Texture, u32),
    /// A cube map.
    Cube(&'a Texture),
}

/// The shadow pass: its maps, one per size in use (made once, reused).
pub struct ShadowPass {
    gl: Gl,
    /// What each map holds now, so that a light whose map would come out the same is not
    /// drawn again (static shadows: the viewer's and a screenshot loop's frames).
    held: HashMap<Slot, Drawn>,
    /// Reuse maps that would come out the same (on by default).
    pub reuse: bool,
    /// Maps (or cube faces) drawn so far, for tests and the bench.
    pub drawn: u64,
    /// The per-light mode's one map per size: an array of one layer.
    maps: HashMap<u32, MapArray>,
    cubes: HashMap<u32, MapCube>,
    /// The single-pass mode's maps, one layer per light.
    array: Option<MapArray>,
}

impl Pass for ShadowPass {
    const INFO: PassInfo = PassInfo {
        name: "shadow",
        about: "each light's depth map, front faces culled (the paper's)",
        timed: true,
        programs: &[&MAP, &CUBE],
        views: &[ViewDesc {
            name: "shadow",
            about: "light K's shadow map, linear depth, near = white",
            show: Show::ShadowMap,
        }],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(ShadowPass {
            gl: gl.clone(),
            held: HashMap::new(),
            reuse: true,
            drawn: 0,
            maps: HashMap::new(),
            cubes: HashMap::new(),
            array: None,
        })
    }
}

/// A map of the pass: a layer of the single-pass array, or the per-light map or cube of a size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Slot {
    Layer(usize),
    Map(u32),
    Cube(u32),
}

/// What a map was drawn from: the scene's state, the light's projection, the pass's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Drawn {
    generation: u64,
    projection: ShadowProjection,
    settings: ShadowSettings,
}

impl Drawn {
    fn of(scene: &GpuScene, projection: &ShadowProjection, settings: &ShadowSettings) -> Self {
        Drawn {
            generation: scene.generation,
            projection: *projection,
            settings: *settings,
        }
    }
}

impl ShadowPass {
    /// Whether `slot` already holds what drawing `drawn` would give; else notes that it will.
    fn holds(&mut self, slot: Slot, drawn: Drawn) -> bool {
        if self.reuse && self.held.get(&slot) == Some(&drawn) {
            return true;
        }
        self.held.insert(slot, drawn);
        self.drawn += 1;
        false
    }

    /// Forgets what every map holds (new programs, or reuse turned off and on).
    pub fn forget(&mut self) {
        self.held.clear();
    }

    /// The per-light 2D map of `size` (a one-layer array), made on first use.
    pub fn map(&mut self, size: u32) -> Result<&Texture> {
        if !self.maps.contains_key(&size) {
            self.maps.insert(size, MapArray::new(&self.gl, size, 1)?);
        }
        Ok(&self.maps[&size].depth)
    }

    /// The per-light 2D map of `size`, if it was made.
    pub fn map_ref(&self, size: u32) -> Option<&Texture> {
        self.maps.get(&size).map(|m| &m.depth)
    }

    fn cube(&mut self, size: u32) -> Result<&MapCube> {
        if !self.cubes.contains_key(&size) {
            let depth = Texture::new_cube_depth(&self.gl, size)?;
            let faces = (0..6)
                .map(|f| Framebuffer::cube_face(&self.gl, &depth, f))
                .collect::<Result<Vec<_>>>()?;
            self.cubes.insert(size, MapCube { depth, faces });
        }
        Ok(&self.cubes[&size])
    }

    fn state(settings: &ShadowSettings, double_sided: bool) -> DrawState {
        let bias = settings.bias_constant != 0.0 || settings.bias_slope != 0.0;
        DrawState {
            depth_test: DepthTest::Less,
            depth_write: true,
            cull: match settings.cull {
                ShadowCull::Front => Cull::Front,
                ShadowCull::Back => Cull::Back,
                ShadowCull::None => Cull::None,
                ShadowCull::Material if double_sided => Cull::None,
                ShadowCull::Material => Cull::Back,
            },
            polygon_offset: bias.then_some((settings.bias_slope, settings.bias_constant)),
            ..Default::default()
        }
    }

    /// Clears `fb` and draws into it the objects whose bounds reach into the frustum of
    /// `view_projection`; returns how many were drawn.
    fn draw_objects(
        &self,
        fb: &Framebuffer,
        program: &Program,
        scene: &GpuScene,
        view_projection: &Mat4,
        settings: &ShadowSettings,
    ) -> usize {
        fb.clear(&[Clear::Depth(1.0)]);
        program.set_mat4("u_light_view_projection", view_projection);
        let mut drawn = 0;
        for object in &scene.objects {
            if !in_frustum(view_projection, object.bounds) {
                continue;
            }
            // A mirrored object's faces wind the other way: cull by what is front for it.
            DrawState {
                front_face: object.front_face,
                ..Self::state(settings, object.double_sided)
            }
            .apply(&self.gl);
            program.set_mat4("u_model", &object.model);
            object.bind_alpha(program);
            object.mesh.draw();
            drawn += 1;
        }
        drawn
    }

    /// Makes sure the single-pass mode's array holds `layers` maps of `size`; remade only when
    /// it must grow or change size.
    pub fn array(&mut self, size: u32, layers: u32) -> Result<()> {
        let fits = self
            .array
            .as_ref()
            .is_some_and(|a| a.size == size && a.layers.len() as u32 >= layers);
        if !fits {
            self.array = Some(MapArray::new(&self.gl, size, layers)?);
            self.held.retain(|slot, _| !matches!(slot, Slot::Layer(_)));
        }
        Ok(())
    }

    /// The single-pass array, if made.
    pub fn array_ref(&self) -> Option<&Texture> {
        self.array.as_ref().map(|a| &a.depth)
    }

    /// Renders one light's 2D map, `projection`, into `layer` of the array (made by
    /// [`ShadowPass::array`]), unless the layer holds it already.
    pub fn draw_layer(
        &mut self,
        programs: &Programs,
        scene: &GpuScene,
        projection: &ShadowProjection,
        layer: usize,
        settings: &ShadowSettings,
    ) -> Result<()> {
        let ShadowProjection::Map {
            view_projection, ..
        } = *projection
        else {
            return Ok(());
        };
        let drawn = Drawn::of(scene, projection, settings);
        if self.array.is_none() || self.holds(Slot::Layer(layer), drawn) {
            return Ok(());
        }
        let Some(array) = self.array.as_ref() else {
            return Ok(());
        };
        let view_projection = &view_projection;
        let p = programs.get(MAP.plain())?;
        p.bind();
        self.draw_objects(&array.layers[layer], &p, scene, view_projection, settings);
        Ok(())
    }

    /// Renders the shadow map(s) of one light — depth of the faces left by `settings.cull`,
    /// with its slope-scaled bias, through `projection`, into the map of `size` — and returns
    /// where they are. A map that holds what it would draw already is not drawn again.
    pub fn draw(
        &mut self,
        programs: &Programs,
        scene: &GpuScene,
        projection: &ShadowProjection,
        size: u32,
        settings: &ShadowSettings,
    ) -> Result<ShadowMap<'_>> {
        match *projection {
            ShadowProjection::None => Ok(ShadowMap::None),
            ShadowProjection::Map {
                view_projection, ..
            } => {
                self.map(size)?;
                let held = self.holds(Slot::Map(size), Drawn::of(scene, projection, settings));
                let map = &self.maps[&size];
                if held {
                    return Ok(ShadowMap::Layer(&map.depth, 0));
                }
                let p = programs.get(MAP.plain())?;
                p.bind();
                self.draw_objects(&map.layers[0], &p, scene, &view_projection, settings);
                Ok(ShadowMap::Layer(&map.depth, 0))
            }
            ShadowProjection::Cube {
                position,
                near,
                far,
            } => {
                self.cube(size)?;
                let held = self.holds(Slot::Cube(size), Drawn::of(scene, projection, settings));
                let cube = &self.cubes[&size];
                if held {
                    return Ok(ShadowMap::Cube(&cube.depth));
                }
                let p = programs.get(CUBE.plain())?;
                p.bind();
                p.set_vec3("u_light_position", position);
                p.set_f32("u_far", far);
                for (face, vp) in cube_faces(position, near, far).iter().enumerate() {
                    self.draw_objects(&cube.faces[face], &p, scene, vp, settings);
                }
                Ok(ShadowMap::Cube(&cube.depth))
            }
        }
    }
}

/// A light's depth, into a 2D map (or a layer of the array).
static MAP: Shader = Shader::new("shadow", "shadow.vert", "shadow.frag");
/// A point light's distance, into one face of a cube map.
static CUBE: Shader = Shader::new("shadow_cube", "shadow.vert", "shadow_cube.frag");

#[cfg(test)]
mod tests {
    use super::*;

    fn on_sphere(center: Vec3, radius: f32) -> impl Iterator<Item = Vec3> {
        (0..200).map(move |i| {
            let t = i as f32 * 0.7;
            center
                + radius
                    * Vec3::new(
                        t.cos() * (t * 0.3).sin(),
                        (t * 0.3).cos(),
                        t.sin() * (t * 0.3).sin(),
                    )
        })
    }

    fn inside(m: &Mat4, p: Vec3) -> bool {
        let c = *m * p.extend(1.0);
        c.w > 0.0 && (c.truncate() / c.w).abs().max_element() <= 1.0
    }

    #[test]
    fn a_distant_point_light_gets_a_2d_map_containing_the_sphere() {
        let (center, radius) = (Vec3::new(1.0, 0.5, -2.0), 3.0);
        let light = Light::point(Vec3::new(8.0, 9.0, 4.0), Vec3::ONE, 1.0);
        let ShadowProjection::Map {
            view_projection, ..
        } = plan(&light, center, radius)
        else {
            panic!("expected a 2D map")
        };
        for p in on_sphere(center, radius) {
            assert!(inside(&view_projection, p), "{p}");
        }
    }

    #[test]
    fn a_point_light_inside_the_scene_gets_the_cube_map() {
        let light = Light::point(Vec3::new(0.0, 0.5, 0.0), Vec3::ONE, 1.0);
        assert!(matches!(
            plan(&light, Vec3::ZERO, 2.0),
            ShadowProjection::Cube { .. }
        ));
        let mut off = light;
        off.shadow = false;
        assert_eq!(plan(&off, Vec3::ZERO, 2.0), ShadowProjection::None);
    }

    #[test]
    fn frustum_test_keeps_what_is_inside_and_drops_what_is_behind() {
        let light = Light::spot(
            Vec3::new(0.0, 5.0, 0.0),
            Vec3::NEG_Y,
            10.0,
            15.0,
            Vec3::ONE,
            1.0,
        );
        let ShadowProjection::Map {
            view_projection, ..
        } = plan(&light, Vec3::ZERO, 3.0)
        else {
            panic!()
        };
        assert!(in_frustum(
            &view_projection,
            (Vec3::splat(-0.1), Vec3::splat(0.1))
        ));
        // Above the light, and far to the side: outside.
        assert!(!in_frustum(
            &view_projection,
            (Vec3::new(-0.1, 6.0, -0.1), Vec3::new(0.1, 7.0, 0.1))
        ));
        assert!(!in_frustum(
            &view_projection,
            (Vec3::new(20.0, 0.0, 0.0), Vec3::new(21.0, 1.0, 1.0))
        ));
    }

    #[test]
    fn cube_faces_cover_every_direction() {
        let faces = cube_faces(Vec3::ZERO, 0.1, 10.0);
        for p in on_sphere(Vec3::ZERO, 5.0) {
            assert!(faces.iter().any(|f| inside(f, p)), "{p}");
        }
    }

    #[test]
    fn directional_and_spot_maps_contain_the_sphere() {
        let (center, radius) = (Vec3::new(0.0, 1.0, 0.0), 2.0);
        let sun = Light::directional(Vec3::new(-1.0, -2.0, 0.5), Vec3::ONE, 1.0);
        let ShadowProjection::Map {
            view_projection, ..
        } = plan(&sun, center, radius)
        else {
            panic!()
        };
        for p in on_sphere(center, radius) {
            assert!(inside(&view_projection, p), "{p}");
        }
        // A spot light aimed at the centre, with a cone wider than the sphere's angular size.
        let pos = Vec3::new(0.0, 8.0, 0.0);
        let spot = Light::spot(pos, center - pos, 20.0, 25.0, Vec3::ONE, 1.0);
        let ShadowProjection::Map {
            view_projection, ..
        } = plan(&spot, center, radius)
        else {
            panic!()
        };
        for p in on_sphere(center, radius) {
            assert!(inside(&view_projection, p), "{p}");
        }
    }
}
