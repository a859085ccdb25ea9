//! Two headless renderers on one thread: each draws on its own context, whichever was made
//! last (a test harness's fixtures, a tool comparing two settings side by side).

use pbr_gl::{DeviceChoice, HeadlessRenderer, Scene};

fn small(scene: &Scene, size: u32) -> Scene {
    let mut s = scene.clone();
    s.render.width = size;
    s.render.height = size;
    s
}

#[test]
fn two_renderers_on_one_thread_each_draw_their_own_frame() {
    let scene = small(&Scene::default_scene().unwrap(), 48);
    let alone = HeadlessRenderer::new(DeviceChoice::Software)
        .unwrap()
        .render(&scene, 0.0)
        .unwrap()
        .image;
    let mut first = HeadlessRenderer::new(DeviceChoice::Software).unwrap();
    assert!(first.render(&scene, 0.0).unwrap().image == alone);
    // The second's context is current once it is made; its objects and targets (another
    // size) share the first's names, each in its own context.
    let mut second = HeadlessRenderer::new(DeviceChoice::Software).unwrap();
    let other = small(&scene, 40);
    assert_eq!(
        second.render(&other, 0.0).unwrap().image.dimensions(),
        (40, 40)
    );
    for _ in 0..2 {
        let a = first.render(&scene, 0.0).unwrap().image;
        let b = second.render(&other, 0.0).unwrap().image;
        assert_eq!(a.dimensions(), (48, 48));
        assert_eq!(b.dimensions(), (40, 40));
        assert!(
            a == alone,
            "the first renderer's frame differs from one renderer's alone"
        );
    }
    // Dropped while the second's context is current, the first deletes its own objects.
    let before = second.render(&other, 0.0).unwrap().image;
    drop(first);
    let after = second.render(&other, 0.0).unwrap().image;
    assert!(
        before == after,
        "dropping the first renderer changed the second's frame"
    );
}
