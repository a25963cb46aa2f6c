"""scripts/check-layers on small source trees: the circles it must find, by
the references that make them, and the trees it must pass."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "check-layers")

if not os.path.exists(SCRIPT):
    pytest.skip("not run from a clone of the repository", allow_module_level=True)


def tree(tmp_path, files: dict[str, str]) -> str:
    for rel, text in files.items():
        path = tmp_path / "src" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text.lstrip("\n"), encoding="utf-8")
    return str(tmp_path / "src")


def check(src: str) -> tuple[int, str]:
    r = subprocess.run([sys.executable, SCRIPT, src], capture_output=True, text=True)
    assert r.stderr == ""
    return r.returncode, r.stdout


# Each case: the tree's files, the exit status, lines the output must
# have and lines it must not.
TREES = [
    pytest.param({
        "lib.rs": "mod a;\nmod b;\npub use a::A;\n",
        "a.rs": "use crate::b::B;\npub struct A(B);\n",
        "b.rs": "pub struct B;\n\npub fn f() -> usize {\n    crate::a::size()\n}\n",
    }, 1, [
        "circle among files (2): a.rs b.rs",
        "a.rs -> b.rs: a.rs:1 (crate::b::B)",
        "b.rs -> a.rs: b.rs:4 (crate::a::size)",
        "1 circle(s)",
    ], [], id="two_files_that_import_each_other"),
    # Paths in comments, doc comments and strings, `pub(crate)`, the
    # root's re-exports and a test module's `use super::*` make no edges.
    pytest.param({
        "lib.rs": "pub mod a;\npub mod b;\npub use crate::a::A;\npub use b::B;\n",
        "a.rs": """
use crate::b::{self, B};
/// Uses [`crate::b::B`]; see also `crate::lib`.
pub(crate) struct A(B);
// crate::b::g() would be fine too.
pub const NOTE: &str = "crate::b::B and super::b::B";
pub const RAW: &str = r#"crate::b::B "quoted" "#;
pub fn label<'a>(x: &'a str) -> char {
    let _ = x;
    '"'
}
#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn t() {
        let _ = A(crate::b::B);
    }
}
""",
        "b.rs": "/* crate::a::A, /* nested */ still a comment */\npub struct B;\n",
    }, 0, ["no circle among the 3 files"], [], id="a_clean_tree_passes"),
    pytest.param({
        "lib.rs": "mod g;\n",
        "g/mod.rs": "mod x;\nmod y;\n",
        "g/x.rs": "use super::{y::{Y, Z as W}, Other};\npub struct X;\n",
        "g/y.rs": "pub struct Y;\npub struct Z;\npub fn f() -> super::x::X {\n    super::x::X\n}\n",
    }, 1, [
        "circle among files (2): g/x.rs g/y.rs",
        "g/x.rs -> g/y.rs: g/x.rs:1 (super::y::Y), g/x.rs:1 (super::y::Z)",
        "g/y.rs -> g/x.rs: g/y.rs:3 (super::x::X), g/y.rs:4 (super::x::X)",
    ], [
        "g/x.rs -> g/mod.rs",  # `super::Other` names g itself: an edge to g/mod.rs, not a circle
    ], id="super_paths_and_use_groups"),
    # No file imports a file that imports it back, but a.rs and the folder
    # f/ do: a.rs -> f/x.rs, f/y.rs -> a.rs.
    pytest.param({
        "lib.rs": "mod a;\nmod f;\n",
        "a.rs": "use crate::f::x::X;\npub struct A;\n",
        "f/mod.rs": "pub mod x;\npub mod y;\n",
        "f/x.rs": "pub struct X;\n",
        "f/y.rs": "pub fn make() -> crate::a::A {\n    crate::a::A\n}\n",
    }, 1, [
        "circle among the entries of the source root (2): a.rs f/",
        "a.rs -> f/: a.rs:1 (crate::f::x::X)",
        "f/ -> a.rs: f/y.rs:1 (crate::a::A), f/y.rs:2 (crate::a::A)",
    ], ["circle among files"], id="a_file_and_a_folder_that_import_each_other"),
    pytest.param({
        "lib.rs": "mod p;\nmod q;\n",
        "p/mod.rs": "pub mod one;\npub mod two;\n",
        "p/one.rs": "pub use crate::q::three::T;\n",
        "p/two.rs": "pub struct Two;\n",
        "q/mod.rs": "pub mod three;\npub mod four;\n",
        "q/three.rs": "pub struct T;\n",
        "q/four.rs": "pub fn f(_: crate::p::two::Two) {}\n",
    }, 1, [
        "circle among the entries of the source root (2): p/ q/",
        "p/ -> q/: p/one.rs:1 (crate::q::three::T)",
        "q/ -> p/: q/four.rs:1 (crate::p::two::Two)",
    ], [], id="two_folders_that_import_each_other"),
    pytest.param({
        "lib.rs": "mod a;\nmod b;\nmod c;\nmod d;\n",
        "a.rs": "use crate::b::B;\n",
        "b.rs": "use crate::c::C;\n",
        "c.rs": "use crate::a::A;\nuse crate::d::D;\n",
        "d.rs": "pub struct D;\n",
    }, 1, [
        "circle among files (3): a.rs b.rs c.rs",
        "e.g. a.rs -> b.rs -> c.rs -> a.rs",
    ], [
        "c.rs -> d.rs",  # d.rs is outside the circle
    ], id="a_longer_circle_is_printed_with_a_closed_path"),
]  # fmt: skip


@pytest.mark.parametrize(("files", "status", "present", "absent"), TREES)
def test_tree(tmp_path, files, status, present, absent):
    rc, out = check(tree(tmp_path, files))
    assert rc == status, out
    for line in present:
        assert line in out
    for line in absent:
        assert line not in out


def test_bad_arguments(tmp_path):
    r = subprocess.run([sys.executable, SCRIPT, str(tmp_path / "missing")], capture_output=True, text=True)
    assert r.returncode == 2
    assert "is not a folder" in r.stderr
