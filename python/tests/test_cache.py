"""The disk cache of precomputed environments from Python: a renderer given a folder writes
its environment there once and a second renderer reads it, with the same pixels as one
without a cache; False is no cache; anything else is a TypeError."""

import numpy as np
import pytest

import pbr_gl


def scene():
    s = pbr_gl.Scene.default()
    s.set_environment("studio")
    return s


def test_a_second_renderer_reads_what_the_first_cached(tmp_path):
    with pbr_gl.Renderer(cache=False) as r:
        computed = r.render(scene(), width=48, height=48).color
    with pbr_gl.Renderer(cache=tmp_path) as r:
        first = r.render(scene(), width=48, height=48).color
    entries = sorted(tmp_path.iterdir())
    assert len(entries) == 1 and entries[0].name.startswith("environment-")
    with pbr_gl.Renderer(cache=str(tmp_path)) as r:
        cached = r.render(scene(), width=48, height=48).color
    assert sorted(tmp_path.iterdir()) == entries, "read, not another entry"
    np.testing.assert_array_equal(first, computed)
    np.testing.assert_array_equal(cached, computed)


def test_no_cache_writes_nothing_and_a_wrong_value_is_a_type_error(tmp_path, monkeypatch):
    monkeypatch.setenv("PBR_GL_CACHE_DIR", str(tmp_path / "from the environment"))
    with pbr_gl.Renderer(cache=False) as r:
        r.render(scene(), width=32, height=32)
    assert not (tmp_path / "from the environment").exists()
    with pbr_gl.Renderer() as r:  # None: the environment's folder
        r.render(scene(), width=32, height=32)
    assert len(list((tmp_path / "from the environment").iterdir())) == 1
    with pytest.raises(TypeError, match="cache: a folder"):
        pbr_gl.Renderer(cache=3)
