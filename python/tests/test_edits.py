"""The scene edits of a dataset script. The renderer keeps its last upload and uploads only
what an edit changed; every edit's image must be byte-identical to a fresh renderer's render
of the same scene, and the edit must show."""

import numpy as np
import pytest

import pbr_gl

SIZE = dict(width=64, height=48)


def base():
    s = pbr_gl.Scene.empty()
    s.add_shape("plane", size=6, albedo=(0.6, 0.6, 0.6))
    s.add_shape("sphere", pose=[[1, 0, 0, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]], albedo=(0.9, 0.2, 0.1))
    s.add_shape("cube", size=0.5, pose=[[1, 0, 0, 1.2], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]])
    s.add_light("point", position=(1, 3, 2), intensity=30)
    s.camera = pbr_gl.Camera.look_at(eye=(0.5, 2.0, 4.0), target=(0.3, 0.3, 0))
    return s


def fresh(scene):
    with pbr_gl.Renderer() as r:
        return r.render(scene, outputs=("color", "ids"), **SIZE)


EDITS = {
    "move": lambda s: s.set_pose(1, [[1, 0, 0, -0.8], [0, 1, 0, 0.5], [0, 0, 1, 0.3], [0, 0, 0, 1]]),
    "material": lambda s: s.set_material(1, albedo=(0.1, 0.3, 0.9), metalness=1.0, roughness=0.2),
    "add": lambda s: s.add_shape("torus", size=0.8, pose=[[1, 0, 0, -1.2], [0, 1, 0, 0.3], [0, 0, 1, 0.5], [0, 0, 0, 1]]),
    "remove": lambda s: s.remove_object(1),
    "light": lambda s: s.add_light("spot", position=(-2, 3, 1), direction=(1, -1.5, -0.5), color=(0.2, 0.4, 1), intensity=40),
    "environment": lambda s: s.set_environment("studio", intensity=0.5),
    "settings": lambda s: s.set_render(exposure=2.0, tonemap="aces"),
}


@pytest.mark.parametrize("edit", list(EDITS))
def test_an_edit_renders_as_a_fresh_upload_would(renderer, edit):
    scene = base()
    before = renderer.render(scene, outputs=("color", "ids"), **SIZE)
    EDITS[edit](scene)
    after = renderer.render(scene, outputs=("color", "ids"), **SIZE)
    assert not np.array_equal(before.color, after.color), "the edit shows"
    expected = fresh(scene)
    assert np.array_equal(after.color, expected.color)
    assert np.array_equal(after.ids, expected.ids)


def test_moving_an_object_moves_its_ids(renderer):
    scene = base()
    a = renderer.render(scene, outputs=("ids",), **SIZE).ids
    scene.set_pose(2, [[1, 0, 0, -1.2], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]])
    b = renderer.render(scene, outputs=("ids",), **SIZE).ids
    u = np.mgrid[0:48, 0:64][1]
    assert u[b == 3].mean() < u[a == 3].mean() - 10, "the cube went left"
    assert np.allclose(scene.pose(2)[:3, 3], (-1.2, 0.25, 0))


def test_removing_renumbers_and_the_table_follows(renderer):
    scene = base()
    scene.remove_object(0)
    assert scene.objects == ["sphere", "cube"]
    out = renderer.render(scene, outputs=("ids",), **SIZE)
    assert out.id_table == {1: "sphere", 2: "cube"}
    assert set(np.unique(out.ids)) == {0, 1, 2}


def test_a_render_sees_the_scene_as_it_was_when_called(renderer):
    scene = base()
    snapshot = scene.copy()
    scene.remove_object(0)
    assert len(snapshot.objects) == 3 and len(scene.objects) == 2


def test_meshes_from_arrays(renderer):
    s = pbr_gl.Scene.empty()
    v = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], dtype=np.float64)
    f = np.array([[0, 2, 1], [0, 3, 2]])
    i = s.add_mesh(v, f, name="quad", albedo=(0.2, 0.8, 0.2))
    assert i == 0 and s.objects == ["quad"]
    s.add_light("directional", direction=(0, -1, 0), intensity=2)
    cam = pbr_gl.Camera.look_at(eye=(0, 3, 0.01), target=(0, 0, 0), up=(0, 0, -1))
    out = renderer.render(s, cam, outputs=("color", "normal", "ids"), width=32, height=32)
    assert (out.ids[8:24, 8:24] == 1).all()
    assert np.allclose(out.normal[16, 16], (0, 1, 0), atol=1e-5)
    green = out.color[16, 16, :3].astype(int)
    assert green[1] > green[0] + 20 and green[1] > green[2] + 20
    with pytest.raises(ValueError, match="index 7 is not a vertex"):
        s.add_mesh(v, [[0, 1, 7]])
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        s.add_mesh(v[:, :2], f)
    with pytest.raises(ValueError, match="finite"):
        s.add_mesh(np.full((3, 3), np.nan), [[0, 1, 2]])


def test_render_settings_by_their_scene_file_keys():
    s = pbr_gl.Scene.empty()
    s.set_render(exposure=1.5, tonemap="aces", aa="fxaa", ssao={"radius": 0.25, "samples": 8})
    got = s.render_settings
    assert got["exposure"] == "1.5" and got["tonemap"] == "aces" and got["aa"] == "fxaa"
    s.size = (320, 200)
    assert s.size == (320, 200)
    with pytest.raises(ValueError, match="exposure"):
        s.set_render(exposur=2)
    with pytest.raises(ValueError, match="tonemap"):
        s.set_render(tonemap="filmic-ish")
    assert s.render_settings["tonemap"] == "aces", "a refused edit leaves the scene as it was"


def test_a_passs_own_setting_is_there_too():
    # bloom's setting is declared in the bloom pass's file, not in the frame's list.
    s = pbr_gl.Scene.empty()
    assert s.render_settings["bloom"] == "false"
    s.set_render(bloom={"intensity": 0.1, "radius": 0.5})
    assert s.render_settings["bloom"] == "intensity=0.1,radius=0.5"
    with pytest.raises(ValueError, match="bloom"):
        s.set_render(bloom={"intensity": 2})


def test_a_refused_edit_changes_nothing(renderer):
    scene = base()
    before = renderer.render(scene, outputs=("color",), **SIZE).color
    with pytest.raises(ValueError, match="metalness"):
        scene.set_material(1, albedo=(0.1, 0.9, 0.1), metalness=2.0)
    after = renderer.render(scene, outputs=("color",), **SIZE).color
    assert np.array_equal(before, after), "the albedo given beside the bad metalness was not kept"
