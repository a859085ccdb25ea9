"""Bad input raises a Python exception carrying pbr-gl's message: what, where, how to fix."""

import pathlib

import numpy as np
import pytest

import pbr_gl


def test_a_missing_file_names_itself(tmp_path):
    missing = tmp_path / "nope.glb"
    with pytest.raises(pbr_gl.FileError, match="nope.glb") as e:
        pbr_gl.Scene.load(missing)
    assert isinstance(e.value, pbr_gl.Error)


def test_a_scene_file_typo_names_the_line_and_the_fix(tmp_path):
    with pytest.raises(pbr_gl.FileError, match=r":3:1: .*did you mean `exposure`") as e:
        pbr_gl.Scene.from_toml("[render]\nwidth = 64\nexposur = 2\n")
    assert "exposure" in str(e.value)


def test_a_corrupt_png_is_a_file_error(tmp_path):
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"\x89PNG\r\n\x1a\nnot really")
    (tmp_path / "s.toml").write_text(
        '[[object]]\nmesh = "sphere"\nalbedo = "bad.png"\n'
    )
    with pytest.raises(pbr_gl.FileError, match="bad.png"):
        pbr_gl.Scene.load(tmp_path / "s.toml")


def test_malformed_obj_files_are_errors_not_crashes(assets):
    s = pbr_gl.Scene.empty()
    found = sorted((assets / "obj-robustness").rglob("*.obj"))
    assert found
    refused = 0
    for path in found:
        try:
            s.add_file(path)
        except pbr_gl.FileError as e:
            assert path.name in str(e)
            refused += 1
    assert refused >= 1


def test_bad_arguments_are_value_errors(renderer):
    scene = pbr_gl.Scene.default()
    with pytest.raises(ValueError, match="unknown output"):
        renderer.render(scene, outputs=("colour",))
    with pytest.raises(ValueError, match="depth="):
        renderer.render(scene, outputs=("depth",), depth="euclid")
    with pytest.raises(ValueError, match="image size"):
        renderer.render(scene, width=0, height=10)
    with pytest.raises(ValueError, match="device"):
        pbr_gl.Renderer(device="quantum")
    with pytest.raises(IndexError, match="3 objects|6 objects"):
        scene.set_material(17, albedo=(1, 0, 0))
    with pytest.raises(ValueError, match="light kind"):
        scene.add_light("area")
    with pytest.raises(ValueError, match="albedo"):
        scene.set_material(0, albedo=(2, 0, 0))


def test_a_closed_renderer_says_so():
    r = pbr_gl.Renderer()
    r.close()
    with pytest.raises(pbr_gl.DeviceError, match="closed"):
        r.render(pbr_gl.Scene.empty())
