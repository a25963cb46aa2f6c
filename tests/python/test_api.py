"""The public surface: docstrings, the stub, the package layout, the README's one-liner."""

from __future__ import annotations

import ast
import inspect
import os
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
    for cls in (hydroarm.Simulation, hydroarm.Crossing):
        for name in public(cls):
            obj = getattr(cls, name)
            if callable(obj) and not inspect.getdoc(obj):
                missing.append(f"{cls.__name__}.{name}")
    from hydroarm import columns, hydraulics, paper_cases, simulation, trajectory, workspace

    for module in (hydroarm.paper, hydroarm.presets, columns, hydraulics, paper_cases, simulation, trajectory, workspace):
        for name in module.__all__:
            obj = getattr(module, name)
            if callable(obj) and not inspect.getdoc(obj):
                missing.append(f"{module.__name__}.{name}")
    assert not missing


NOT_PER_STATE = {
    "from_file", "from_toml", "from_json", "from_dict", "preset", "to_file", "to_toml", "to_json",
    "replace", "with_payload", "summary", "inertial_parameter_names", "inertial_parameters",
}  # fmt: skip


def test_arm_methods_document_shapes():
    # Every per-state method documents its shapes in the arm's n.
    for name in public(hydroarm.Arm):
        obj = getattr(hydroarm.Arm, name)
        if callable(obj) and name not in NOT_PER_STATE:
            doc = inspect.getdoc(obj)
            assert "(n,)" in doc or "(N, n)" in doc, name
            assert "Returns:" in doc, name


def test_readme_one_liner():
    out = subprocess.run(
        [sys.executable, "-c", "import hydroarm; print(hydroarm.Arm().inverse_dynamics([0, 0.1, 0.1], [0, 0, 0], [0, 0, 0]))"],
        capture_output=True, text=True, check=True,
    ).stdout
    assert "1194.27" in out and "1029.23" in out


def test_typed_package_files():
    import importlib.resources as resources

    files = {p.name for p in resources.files("hydroarm").iterdir()}
    assert {
        "py.typed", "_native.pyi", "__init__.py", "arm.py", "simulation.py", "presets.py", "errors.py",
        "_convert.py", "paper.py", "paper_cases.py", "workspace.py", "hydraulics.py", "trajectory.py",
        "columns.py",
    } <= files  # fmt: skip


def test_init_only_reexports():
    # __init__.py defines nothing: imports, __all__ and __version__ only.
    path = os.path.join(os.path.dirname(hydroarm.__file__), "__init__.py")
    tree = ast.parse(open(path, encoding="utf-8").read())
    for node in tree.body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            continue  # the module docstring
        targets = [node.target] if isinstance(node, ast.AnnAssign) else getattr(node, "targets", [])
        names = [t.id for t in targets if isinstance(t, ast.Name)]
        assert names and set(names) <= {"__all__", "__version__"}, ast.dump(node)[:200]
    for name in hydroarm.__all__:
        assert hasattr(hydroarm, name), name


def test_errors_module_reexports_the_native_classes():
    for name in hydroarm.errors.__all__:
        if name != "REACH_REASONS":
            assert getattr(hydroarm.errors, name) is getattr(hydroarm._native, name) is getattr(hydroarm, name)


def test_stub_matches_native_module():
    pytest.importorskip("mypy")
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "hydroarm._native"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
