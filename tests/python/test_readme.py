"""The README's examples run as written: the quick start's shell lines (in a
temporary folder) and the Python example. The code is taken from README.md
itself, so that the test follows the README. (The Rust example is a doc
test of the core crate.)"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def blocks(lang: str, section: str):
    """The ```lang code blocks of the README section whose heading starts with ``section``."""
    parts = re.split(r"^## ", README, flags=re.M)
    body = next(p for p in parts if p.startswith(section))
    return re.findall(rf"^```{lang}\n(.*?)^```", body, flags=re.M | re.S)


def shell_lines():
    """The quick start's command lines: `pip install .` is what made this
    module (it is not rerun), `scripts/test` is the suite this test is part of."""
    out = []
    for b in blocks("sh", "Quick start"):
        for line in b.splitlines():
            line = line.strip()
            if not line or line.startswith("scripts/test"):
                continue
            out.append(line[len("pip install . && "):] if line.startswith("pip install . && ") else line)
    return out


def test_the_quick_start_has_the_commands_it_documents():
    lines = shell_lines()
    assert any(line.startswith("hydroarm paper --out paper-out") for line in lines)
    for cmd in ("workspace", "hydraulics", "ik", "id", "simulate", "params"):
        assert any(re.search(rf"hydroarm (--arm \S+ )?{cmd}\b", line) for line in lines), cmd


def test_the_quick_start_shell_lines_run(tmp_path):
    pytest.importorskip("matplotlib")  # the quick start writes figures
    # `hydroarm` as the console script would run it, with this Python
    script = "hydroarm() { %s -m hydroarm \"$@\"; }\nset -e\n" % shlex.quote(sys.executable)
    env = dict(os.environ, MPLBACKEND="Agg")
    for line in shell_lines():
        r = subprocess.run(["bash", "-c", script + line], cwd=tmp_path, capture_output=True, text=True,
                           timeout=600, env=env)
        assert r.returncode == 0, f"{line}\n{r.stdout}\n{r.stderr}"
        assert "Traceback" not in r.stderr, f"{line}\n{r.stderr}"
    # what the lines say they write
    for name in ("paper-out/report.md", "paper-out/params.toml", "ws/workspace.csv", "hyd/hydraulics.csv",
                 "run.csv", "my-arm.toml", "points.csv", "states.csv"):
        assert (tmp_path / name).is_file(), name
    import hydroarm

    assert hydroarm.Arm.from_file(tmp_path / "my-arm.toml") == hydroarm.Arm.preset("compact-excavator")


def test_the_quick_start_outputs_are_gitignored():
    ignored = (ROOT / ".gitignore").read_text(encoding="utf-8").split()
    for name in ("paper-out", "ws", "hyd", "run.csv", "my-arm.toml", "points.csv", "states.csv"):
        assert f"/{name}/" in ignored or f"/{name}" in ignored, name


def test_the_python_example_runs(capsys):
    (code,) = blocks("python", "Python example")
    exec(compile(code, "README.md (Python example)", "exec"), {})
    printed = capsys.readouterr().out
    assert "('slew', 'boom_cylinder', 'stick_cylinder', 'bucket_cylinder')" in printed


def test_the_annotated_arm_loads_as_described():
    import hydroarm

    (toml,) = blocks("toml", "Describing your own arm")
    arm = hydroarm.Arm.from_toml(toml)
    assert arm.warnings == []
    assert arm.coordinate_names == ("slew", "boom_cylinder", "jib_cylinder")


def test_install_and_time_notes():
    # no package index serves hydroarm yet: the docs say how to install it
    site = (ROOT / "docs" / "site" / "index.md").read_text(encoding="utf-8")
    readme, site = " ".join(README.split()), " ".join(site.split())  # the text, not its line breaks
    for text in (readme, site):
        assert "pip install ." in text and "maturin build --release" in text
        assert "about 5 minutes on a 2-core machine" in text
    assert "`pip install hydroarm`" not in site.replace("`pip install hydroarm` finds nothing", "")
    assert "scripts/test" in readme and "about 7 minutes on a 2-core machine" in readme
