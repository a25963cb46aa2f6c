"""The public surface: docstrings, the stub, the README's one-liner."""

from __future__ import annotations

import inspect
import subprocess
import sys

import pytest

import hydroarm


def public(obj):
    return [n for n in dir(obj) if not n.startswith("_")]


def test_every_public_name_has_a_docstring():
    missing = []
    for name in hydroarm.__all__:
        obj = getattr(hydroarm, name)
        if isinstance(obj, (str, tuple)):
            continue  # constants: documented with #: comments
        if not inspect.getdoc(obj):
            missing.append(name)
    for name in public(hydroarm.Arm):
        if not inspect.getdoc(getattr(hydroarm.Arm, name)):
            missing.append(f"Arm.{name}")
    for name in hydroarm.paper.__all__:
        obj = getattr(hydroarm.paper, name)
        if callable(obj) and not inspect.getdoc(obj):
            missing.append(f"paper.{name}")
    assert not missing


def test_arm_methods_document_shapes():
    for name in public(hydroarm.Arm):
        obj = getattr(hydroarm.Arm, name)
        if callable(obj) and name not in ("from_file", "from_toml", "from_json", "to_file", "to_toml", "to_json", "replace"):
            assert "(3,)" in inspect.getdoc(obj) or "(N, 3)" in inspect.getdoc(obj), name


def test_readme_one_liner():
    out = subprocess.run(
        [sys.executable, "-c", "import hydroarm; print(hydroarm.Arm().inverse_dynamics([0, 0.1, 0.1], [0, 0, 0], [0, 0, 0]))"],
        capture_output=True, text=True, check=True,
    ).stdout
    assert "1194.27" in out and "1029.23" in out


def test_typed_package_files():
    import importlib.resources as resources

    files = {p.name for p in resources.files("hydroarm").iterdir()}
    assert {"py.typed", "_native.pyi", "__init__.py", "paper.py"} <= files


def test_stub_matches_native_module():
    pytest.importorskip("mypy")
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "hydroarm._native"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
