//! An object of the scene: its mesh, its material and where it is.

use super::{Material, MeshData};
use glam::{EulerRot, Mat4, Quat, Vec3};
use std::sync::Arc;

/// Where an object is: scale, then rotation (degrees about X, then Y, then Z), then translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Translation.
    pub translate: Vec3,
    /// Rotation in degrees about X, then Y, then Z (world axes).
    pub rotate_deg: Vec3,
    /// Per-axis scale.
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            translate: Vec3::ZERO,
            rotate_deg: Vec3::ZERO,
            scale: Vec3::ONE,
        }
    }
}

impl Transform {
    /// The model matrix: `T * Rz * Ry * Rx * S`.
    pub fn matrix(&self) -> Mat4 {
        let r = self.rotate_deg * (std::f32::consts::PI / 180.0);
        let q = Quat::from_euler(EulerRot::ZYX, r.z, r.y, r.x);
        Mat4::from_scale_rotation_translation(self.scale, q, self.translate)
    }
}

/// One object: a mesh, its material and where it stands.
#[derive(Clone, Debug)]
pub struct Object {
    /// A name for logs and views.
    pub name: String,
    /// The mesh (shared between objects that use the same file).
    pub mesh: Arc<MeshData>,
    /// Its four maps.
    pub material: Material,
    /// Its placement.
    pub transform: Transform,
    /// Where its source file places it, applied before `transform`: a glTF node's world
    /// matrix (any affine matrix, mirrors included); the identity for OBJ objects.
    pub placement: Mat4,
}

impl Object {
    /// An object placed by `transform` alone.
    pub fn new(
        name: impl Into<String>,
        mesh: Arc<MeshData>,
        material: Material,
        transform: Transform,
    ) -> Self {
        Object {
            name: name.into(),
            mesh,
            material,
            transform,
            placement: Mat4::IDENTITY,
        }
    }

    /// The model matrix: `transform.matrix() * placement`.
    pub fn model_matrix(&self) -> Mat4 {
        self.transform.matrix() * self.placement
    }
}
