//! `Renderer::update`: an upload brought up to date with an edited scene renders exactly as
//! a fresh upload of it, whatever the edit, and moving an object uploads nothing again.

mod common;

use pbr_gl::render::View;
use pbr_gl::scene::{ColorMap, MeshData, ScalarMap, Transform};
use pbr_gl::{Light, Scene};
use std::rc::Rc;

fn scene() -> Scene {
    let mut s = Scene::default_scene().unwrap();
    s.render.width = 64;
    s.render.height = 48;
    s
}

type Edit = fn(&mut Scene);

const EDITS: &[(&str, Edit)] = &[
    ("move", |s| s.objects[2].transform.translate.x += 0.7),
    ("material", |s| {
        let m = &mut s.objects[3].material;
        m.albedo = ColorMap::Constant([0.1, 0.3, 0.9]);
        m.roughness = ScalarMap::Constant(0.15);
    }),
    ("add", |s| {
        let mut o = common::constant_object(
            "cube",
            MeshData::cuboid(glam::Vec3::splat(0.6)),
            [0.9, 0.9, 0.2],
            0.0,
            0.4,
            Transform::default(),
        );
        o.transform.translate = glam::Vec3::new(0.0, 0.3, 1.0);
        s.objects.push(o);
    }),
    ("remove", |s| {
        s.objects.remove(1);
    }),
    ("share a mesh", |s| {
        let mesh = s.objects[2].mesh.clone();
        s.objects[4].mesh = mesh;
    }),
    ("environment", |s| {
        s.environment = Some(pbr_gl::scene::environment_named("studio").unwrap())
    }),
    ("light", |s| {
        s.lights.push(Light::point(
            glam::Vec3::new(-1.0, 2.0, 1.0),
            glam::Vec3::ONE,
            8.0,
        ))
    }),
];

#[test]
fn an_updated_upload_renders_as_a_fresh_one() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    for (name, edit) in EDITS {
        let old = scene();
        let mut gpu = r.upload(&old).unwrap();
        let before = r.render_image(&gpu, &View::of(&old, 0.0)).unwrap();
        let mut new = old.clone();
        edit(&mut new);
        r.update(&mut gpu, &old, &new).unwrap();
        let view = View::of(&new, 0.0);
        let updated = r.render_image(&gpu, &view).unwrap();
        let fresh = r.upload(&new).unwrap();
        let expected = r.render_image(&fresh, &view).unwrap();
        assert_ne!(before, updated, "{name}: the edit shows");
        assert_eq!(updated, expected, "{name}: as a fresh upload");
        let data = (r.render_data(&gpu, &view), r.render_data(&fresh, &view));
        assert_eq!(
            data.0.unwrap(),
            data.1.unwrap(),
            "{name}: depth, normals, ids"
        );
    }
}

#[test]
fn moving_an_object_keeps_its_mesh_and_maps() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    let old = scene();
    let mut gpu = r.upload(&old).unwrap();
    let before: Vec<_> = gpu
        .objects
        .iter()
        .map(|o| (o.mesh.clone(), o.albedo.clone()))
        .collect();
    let mut new = old.clone();
    new.objects[1].transform.translate.y += 0.5;
    r.update(&mut gpu, &old, &new).unwrap();
    for (i, (mesh, albedo)) in before.iter().enumerate() {
        assert!(
            Rc::ptr_eq(mesh, &gpu.objects[i].mesh),
            "object {i}'s mesh was uploaded again"
        );
        assert!(
            Rc::ptr_eq(albedo, &gpu.objects[i].albedo),
            "object {i}'s albedo was uploaded again"
        );
    }
    let m = gpu.objects[1].model.w_axis;
    assert!((m.y - new.objects[1].model_matrix().w_axis.y).abs() < 1e-6);
}

#[test]
fn removing_an_object_uploads_none_of_the_others_again() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    let old = scene();
    let mut gpu = r.upload(&old).unwrap();
    let albedos: Vec<_> = gpu.objects.iter().map(|o| o.albedo.clone()).collect();
    let mut new = old.clone();
    new.objects.remove(1);
    r.update(&mut gpu, &old, &new).unwrap();
    assert_eq!(gpu.objects.len(), old.objects.len() - 1);
    for (i, o) in gpu.objects.iter().enumerate() {
        let was = if i == 0 { 0 } else { i + 1 };
        assert!(
            Rc::ptr_eq(&o.albedo, &albedos[was]),
            "object {was} was uploaded again"
        );
    }
}

#[test]
fn a_failed_update_leaves_the_upload_as_it_was() {
    let mut hr = common::renderer();
    let r = hr.renderer();
    let old = scene();
    let mut gpu = r.upload(&old).unwrap();
    let view = View::of(&old, 0.0);
    let before = r.render_image(&gpu, &view).unwrap();
    let mut bad = old.clone();
    bad.objects[0].transform.translate.x = f32::NAN;
    bad.objects[2].transform.scale = glam::Vec3::ZERO;
    let err = r.update(&mut gpu, &old, &bad).unwrap_err().to_string();
    assert!(err.contains("not finite or collapses"), "{err}");
    assert_eq!(gpu.objects.len(), old.objects.len());
    assert_eq!(r.render_image(&gpu, &view).unwrap(), before);
}
