"""Every ```python block of README.md and docs/python.md runs, as written."""

import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", ROOT / "docs" / "python.md"]


def blocks():
    for page in PAGES:
        text = page.read_text()
        for i, m in enumerate(re.finditer(r"^```python\n(.*?)^```", text, re.S | re.M)):
            line = text[: m.start()].count("\n") + 2
            yield pytest.param(m.group(1), id=f"{page.name}:{line}")


@pytest.mark.parametrize("code", list(blocks()))
def test_the_example_runs(code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "<docs>", "exec"), {"__name__": "__docs__"})


def test_there_are_examples():
    assert len(list(blocks())) >= 5
