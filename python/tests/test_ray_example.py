"""examples/python/ray_dataset.py renders a small dataset on a local two-worker Ray cluster,
byte-identical to one process's renders (skipped without Ray; required where
PBR_GL_REQUIRE_RAY=1, as in CI)."""

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "ray_dataset.py"


def test_a_dataset_through_ray(tmp_path):
    try:
        import ray  # noqa: F401
    except ImportError:
        if os.environ.get("PBR_GL_REQUIRE_RAY") == "1":
            pytest.fail("Ray is not installed (pip install ray)")
        pytest.skip("Ray is not installed (pip install ray)")
    out = tmp_path / "dataset"
    run = subprocess.run(
        [sys.executable, str(EXAMPLE), "--scenes", "4", "--views", "2", "--workers", "2",
         "--size", "48", "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert "the same bytes: True" in run.stdout
    files = sorted(out.glob("*.npz"))
    assert len(files) == 8
    view = np.load(files[0])
    assert view["color"].shape == (48, 48, 4) and view["ids"].dtype == np.uint32
    assert view["K"].shape == (3, 3) and view["pose"].shape == (4, 4)
    index = json.loads((out / "index.json").read_text())
    assert set(index) == {"0", "1", "2", "3"}
    assert index["0"]["1"] == "plane"
