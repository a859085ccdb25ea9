"""Fixtures of the pbr_gl suite: one software renderer for the session, and the third-party
assets (skipped with the reason when absent; a failure where PBR_GL_REQUIRE_SHARED_ASSETS=1,
as in CI)."""

import os
import pathlib

import pytest

import pbr_gl


@pytest.fixture(scope="session")
def renderer():
    r = pbr_gl.Renderer()
    yield r
    r.close()


def shared_assets() -> pathlib.Path:
    given = os.environ.get("PBR_GL_SHARED_ASSETS")
    root = pathlib.Path(__file__).resolve().parents[2]
    return pathlib.Path(given) if given else root.parent / "shared" / "assets"


@pytest.fixture
def assets():
    path = shared_assets()
    if not path.is_dir():
        why = f"the third-party assets are not at {path} (set PBR_GL_SHARED_ASSETS)"
        if os.environ.get("PBR_GL_REQUIRE_SHARED_ASSETS") == "1":
            pytest.fail(why)
        pytest.skip(why)
    return path
