"""The type stubs (pbr_gl/_pbr_gl.pyi) name exactly what the module has, with the same
parameters, and every public method has a docstring."""

import ast
import inspect
import pathlib

import pbr_gl
from pbr_gl import _pbr_gl

STUBS = pathlib.Path(__file__).resolve().parents[1] / "pbr_gl" / "_pbr_gl.pyi"


def stub_classes():
    tree = ast.parse(STUBS.read_text())
    classes = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            members = {}
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    members[item.name] = item
                elif isinstance(item, ast.AnnAssign):
                    members[item.target.id] = None
            classes[node.name] = members
    return classes


def public(cls):
    return {n for n in dir(cls) if not n.startswith("__") or n in ("__enter__", "__exit__")} - {
        n for n in dir(object) if n != "__init__"
    }


def test_the_stubs_name_every_class_and_member():
    stubs = stub_classes()
    module = {n for n in dir(_pbr_gl) if isinstance(getattr(_pbr_gl, n), type)}
    assert set(stubs) == module
    for name, members in stubs.items():
        cls = getattr(_pbr_gl, name)
        if issubclass(cls, Exception):
            continue
        have = {n for n in public(cls) if not n.startswith("_") or n in ("_repr_png_", "__enter__", "__exit__")}
        stubbed = set(members) - {"__init__"}
        assert have == stubbed, (name, have ^ stubbed)


def test_the_stubs_parameters_are_the_modules():
    for name, members in stub_classes().items():
        cls = getattr(_pbr_gl, name)
        for member, node in members.items():
            if node is None or any(
                isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list
            ):
                continue
            target = cls if member == "__init__" else getattr(cls, member)
            sig = inspect.signature(target)
            real = [p for p in sig.parameters if p != "self"]
            a = node.args
            stubbed = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg != "self"]
            if a.vararg:
                stubbed.append(a.vararg.arg)
            if a.kwarg:
                stubbed.append(a.kwarg.arg)
            assert real == stubbed, f"{name}.{member}: module {real}, stubs {stubbed}"


def test_every_public_method_has_a_docstring():
    for name in ("Renderer", "Scene", "Camera", "Output"):
        cls = getattr(pbr_gl, name)
        assert cls.__doc__
        for member in public(cls):
            if member.startswith("_"):
                continue
            assert getattr(cls, member).__doc__, f"{name}.{member} has no docstring"
