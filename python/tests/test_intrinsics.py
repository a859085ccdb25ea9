"""A calibrated camera (OpenCV's K and pose) renders known 3D points at the pixels K
predicts, off-centre principal point and fx != fy included."""

import numpy as np
import pytest

import pbr_gl


def rotation_y(deg):
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def project(K, pose, p):
    world_to_cam = np.linalg.inv(pose)
    x = world_to_cam[:3, :3] @ p + world_to_cam[:3, 3]
    return (K @ (x / x[2]))[:2]


@pytest.mark.parametrize("fx,fy,cx,cy", [(120.0, 120.0, 79.5, 59.5), (150.0, 110.0, 60.3, 70.8)])
def test_known_points_land_at_the_predicted_pixels(renderer, fx, fy, cx, cy):
    W, H = 160, 120
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]])
    pose = np.eye(4)  # camera-to-world: x right, y down, z forward
    pose[:3, :3] = rotation_y(10) @ np.diag([1.0, -1.0, -1.0])  # looking down -Z, y up
    pose[:3, 3] = (0.3, 0.2, 4.0)
    cam = pbr_gl.Camera.from_intrinsics(K, W, H, pose)
    assert np.allclose(cam.pose, pose, atol=1e-5)
    assert np.allclose(cam.intrinsics(W, H), K)

    points = [(-0.8, 0.5, 0.0), (0.6, -0.4, 0.3), (0.0, 0.0, -0.5), (0.9, 0.7, -0.2)]
    scene = pbr_gl.Scene.empty()
    for p in points:
        m = np.eye(4)
        m[:3, 3] = p
        scene.add_shape("sphere", size=0.3, pose=m)
    scene.add_light("directional", direction=(0, -1, -1), intensity=3)
    out = renderer.render(scene, cam, outputs=("ids", "depth"))
    assert (out.width, out.height) == (W, H)
    assert np.allclose(out.K, K) and np.allclose(out.pose, pose, atol=1e-5)
    v, u = np.mgrid[0:H, 0:W]
    for i, p in enumerate(points):
        mask = out.ids == i + 1
        assert mask.sum() > 10, f"sphere {i} is seen"
        # A sphere's image under perspective is an ellipse whose centre is not quite the
        # centre's projection; weighted by 1/depth^2 the offset is far below 0.1 px here.
        found = np.array([u[mask].mean(), v[mask].mean()])
        predicted = project(K, pose, np.array(p))
        assert np.abs(found - predicted).max() < 0.5, (i, found, predicted)


def test_a_calibrated_camera_renders_at_its_own_size(renderer):
    K = np.array([[100.0, 0, 40], [0, 100.0, 30], [0, 0, 1]])
    pose = np.eye(4)
    pose[:3, :3] = np.diag([1.0, -1.0, -1.0])
    pose[2, 3] = 3
    cam = pbr_gl.Camera.from_intrinsics(K, 80, 60, pose)
    with pytest.raises(ValueError, match="80x60"):
        renderer.render(pbr_gl.Scene.default(), cam, width=100, height=60)


def test_bad_calibrations_are_refused():
    with pytest.raises(ValueError, match="3x3"):
        pbr_gl.Camera.from_intrinsics([[1, 0], [0, 1]], 10, 10, np.eye(4))
    with pytest.raises(ValueError, match="skew"):
        pbr_gl.Camera.from_intrinsics([[100, 2, 5], [0, 100, 5], [0, 0, 1]], 10, 10, np.eye(4))
    with pytest.raises(ValueError, match="rigid"):
        pbr_gl.Camera.from_intrinsics([[100, 0, 5], [0, 100, 5], [0, 0, 1]], 10, 10, 2 * np.eye(4))


def test_look_at_intrinsics_are_those_of_its_field_of_view():
    cam = pbr_gl.Camera.look_at(eye=(0, 0, 5), target=(0, 0, 0), yfov_deg=60)
    K = cam.intrinsics(200, 100)
    f = 50 / np.tan(np.radians(30))
    assert np.allclose(K, [[f, 0, 99.5], [0, f, 49.5], [0, 0, 1]], atol=1e-3)
    assert np.allclose(cam.eye, (0, 0, 5), atol=1e-5)
    # OpenCV axes: the camera looks along +z of its pose, i.e. towards -Z in the world here.
    assert np.allclose(cam.pose[:3, 2], (0, 0, -1), atol=1e-6)
    with pytest.raises(ValueError, match="parallel"):
        pbr_gl.Camera.look_at(eye=(0, 5, 0), target=(0, 0, 0))
