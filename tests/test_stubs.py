"""The hand-written ``_core.pyi`` describes the compiled module: every public name in one is in
the other (mypy's stubtest needs mypy; this checks names and signatures' parameter names)."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import truck_env._core as core

STUB = Path(__file__).resolve().parents[1] / "truck_env" / "_core.pyi"


def _stub_names() -> tuple[set[str], dict[str, set[str]]]:
    tree = ast.parse(STUB.read_text())
    top: set[str] = set()
    members: dict[str, set[str]] = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("__")}
            # and annotated attributes (the exceptions' fields)
            members[node.name] |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
    return top, members


def test_stub_and_module_have_the_same_public_names() -> None:
    top, members = _stub_names()
    public = {n for n in dir(core) if not n.startswith("_")} | {"__version__"}
    assert top == public, (sorted(top - public), sorted(public - top))
    for cls, names in members.items():
        real = {n for n in dir(getattr(core, cls)) if not n.startswith("_")} - set(dir(BaseException))
        assert names == real, (cls, sorted(names - real), sorted(real - names))


def test_function_parameters_match() -> None:
    tree = ast.parse(STUB.read_text())
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            stub = [a.arg for a in node.args.args]
            real = list(inspect.signature(getattr(core, node.name)).parameters)
            assert stub == real, node.name
