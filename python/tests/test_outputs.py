"""Every output against numbers computed here, independently of the renderer: depth against
the analytic distance to a plane and a sphere, normals against the sphere's, ids exact at
every pixel whose centre ray is clear of an edge."""

import numpy as np
import pytest

import pbr_gl

W, H = 96, 72


def rays(out):
    """World-space unit ray directions through each pixel's centre, and the eye."""
    K, pose = out.K, out.pose
    v, u = np.mgrid[0 : out.height, 0 : out.width].astype(np.float64)
    d = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], -1)
    z_along = d.copy()  # camera-space direction with z = 1
    d = d @ pose[:3, :3].T
    return d / np.linalg.norm(d, axis=-1, keepdims=True), pose[:3, 3], z_along


def sphere_scene(radius=0.5, center=(0.0, 0.0, 0.0)):
    s = pbr_gl.Scene.empty()
    pose = np.eye(4)
    pose[:3, 3] = center
    s.add_shape("sphere", size=2 * radius, pose=pose, albedo=(0.8, 0.2, 0.1))
    s.add_light("point", position=(2, 3, 4), intensity=20)
    return s


def hit_sphere(dirs, eye, center, radius):
    oc = eye - np.asarray(center)
    b = dirs @ oc
    disc = b * b - (oc @ oc - radius * radius)
    t = -b - np.sqrt(np.maximum(disc, 0))
    return np.where(disc > 0, t, np.inf), disc


def test_every_output_has_its_shape_and_type(renderer):
    out = renderer.render(
        pbr_gl.Scene.default(), width=W, height=H,
        outputs=("color", "hdr", "depth", "normal", "ids"),
    )
    assert out.color.shape == (H, W, 4) and out.color.dtype == np.uint8
    assert out.hdr.shape == (H, W, 3) and out.hdr.dtype == np.float32
    assert out.depth.shape == (H, W) and out.depth.dtype == np.float32
    assert out.normal.shape == (H, W, 3) and out.normal.dtype == np.float32
    assert out.ids.shape == (H, W) and out.ids.dtype == np.uint32
    assert np.isfinite(out.hdr).all() and (out.hdr >= 0).all()
    assert (out.color[..., 3] == 255).all()
    assert set(np.unique(out.ids)) <= {0, *out.id_table}
    assert out.id_table[1] == "floor"
    assert len(set(np.unique(out.ids)) - {0}) >= 5, "the floor and the spheres are seen"


def test_only_what_was_asked_is_read_back(renderer):
    out = renderer.render(pbr_gl.Scene.default(), width=32, height=32, outputs=("depth",))
    assert out.depth.shape == (32, 32)
    with pytest.raises(AttributeError, match="color was not rendered"):
        out.color
    assert out._repr_png_() is None


def test_depth_and_normals_of_a_sphere_are_the_analytic_ones(renderer):
    scene, center, radius = sphere_scene(), np.zeros(3), 0.5
    cam = pbr_gl.Camera.look_at(eye=(0.3, 0.4, 2.0), target=(0, 0, 0), yfov_deg=40)
    out = renderer.render(scene, cam, width=W, height=H, outputs=("depth", "normal", "ids"))
    dirs, eye, z_along = rays(out)
    t, disc = hit_sphere(dirs, eye, center, radius)
    inside = disc > 0.02 * radius**2  # clear of the silhouette (and of its tessellation)
    outside = disc < -0.02 * radius**2
    assert inside.sum() > 500 and outside.sum() > 500
    z = t / np.linalg.norm(z_along, axis=-1)  # distance along the view axis
    # The tessellation (64 x 32 quads, 0.098 rad each way) lies inside the true sphere, by at
    # most r (1 - cos(0.139 / 2)) = 1.2e-3 across a quad's diagonal; along a ray that hits at
    # incidence cos c, by that over c.
    cos_in = np.sqrt(np.maximum(disc, 0)) / radius
    err = (out.depth[inside] - z[inside]) * np.linalg.norm(z_along, axis=-1)[inside]
    assert (err > -1e-4).all(), "never in front of the true sphere"
    assert (err * cos_in[inside]).max() < 1.25e-3
    assert np.isinf(out.depth[outside]).all()
    assert (out.ids[inside] == 1).all() and (out.ids[outside] == 0).all()
    p = eye + dirs * t[..., None]
    n = (p - center) / radius
    # Smooth vertex normals of the tessellation: within a few degrees of the true sphere's.
    cos = np.sum(out.normal[inside] * n[inside], axis=-1)
    assert cos.min() > np.cos(np.radians(3))
    assert np.allclose(np.linalg.norm(out.normal[inside], axis=-1), 1, atol=1e-3)
    assert (out.normal[outside] == 0).all()

    ray = renderer.render(scene, cam, width=W, height=H, outputs=("depth",), depth="ray")
    assert np.allclose(ray.depth[inside], out.depth[inside] * np.linalg.norm(z_along, axis=-1)[inside], rtol=1e-5)

    cam_n = renderer.render(scene, cam, width=W, height=H, outputs=("normal",), normal_space="camera")
    expected = n[inside] @ out.pose[:3, :3]  # world -> camera (OpenCV axes)
    assert np.sum(cam_n.normal[inside] * expected, axis=-1).min() > np.cos(np.radians(3))
    assert (cam_n.normal[inside][:, 2] < 0.05).all(), "seen normals face the camera (-z)"


def test_depth_of_a_plane_is_exact(renderer):
    s = pbr_gl.Scene.empty()
    s.add_shape("plane", size=40)
    s.add_light("directional", direction=(0.2, -1, 0.1), intensity=3)
    cam = pbr_gl.Camera.look_at(eye=(0.5, 1.5, 3.0), target=(0, 0, 0), yfov_deg=50)
    out = renderer.render(s, cam, width=W, height=H, outputs=("depth", "normal"), depth="ray")
    dirs, eye, _ = rays(out)
    t = np.where(dirs[..., 1] < -1e-3, -eye[1] / dirs[..., 1], np.inf)
    seen = np.isfinite(t) & (np.abs(eye + dirs * t[..., None])[..., [0, 2]].max(-1) < 19)
    assert seen.sum() > 0.5 * W * H
    rel = np.abs(out.depth[seen] - t[seen]) / t[seen]
    assert rel.max() < 1e-4
    assert np.allclose(out.normal[seen], [0, 1, 0], atol=1e-5)


def test_ids_are_exact_with_antialiasing_on(renderer):
    scene = sphere_scene()
    scene.add_shape("cube", size=0.6, pose=[[1, 0, 0, 1.0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    scene.set_render(aa="ssaa4")
    cam = pbr_gl.Camera.look_at(eye=(0.5, 0.5, 3.0), target=(0.5, 0, 0), yfov_deg=45)
    out = renderer.render(scene, cam, width=W, height=H, outputs=("color", "ids"))
    assert set(np.unique(out.ids)) == {0, 1, 2}
    dirs, eye, _ = rays(out)
    _, disc = hit_sphere(dirs, eye, (0, 0, 0), 0.5)
    clear = np.abs(disc) > 0.02 * 0.25
    sphere = disc > 0
    # Where the centre ray hits the sphere it is the nearer one here; nothing blends ids.
    assert (out.ids[clear & sphere] == 1).all()
    assert (out.ids[clear & ~sphere] != 1).all()
    # The colour is antialiased meanwhile: some edge pixels are blends.
    edge = ~clear
    assert len(np.unique(out.color[edge].reshape(-1, 4), axis=0)) > 3


def test_repr_png_is_a_png_of_the_image(renderer):
    out = renderer.render(pbr_gl.Scene.default(), width=40, height=30)
    png = out._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(png[16:20], "big") == 40 and int.from_bytes(png[20:24], "big") == 30
    assert "40x30" in repr(out)


def test_hdr_is_the_light_before_tone_mapping(renderer):
    s = sphere_scene()
    s.set_render(tonemap="linear", exposure=1.0, gamma="srgb")
    out = renderer.render(s, width=48, height=48, outputs=("color", "hdr"))
    # With no tone mapper the 8-bit image is the sRGB encoding of the clamped radiance.
    lin = np.clip(out.hdr, 0, 1)
    srgb = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * lin ** (1 / 2.4) - 0.055)
    assert np.abs(srgb * 255 - out.color[..., :3]).max() <= 1.5
