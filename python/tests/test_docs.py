"""The stub covers every public name, and help() shows the conventions."""

import ast
import pathlib
import pydoc

import rot

STUB = pathlib.Path(rot.__file__).with_name("_rot.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, methods = set(), set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.ClassDef) and node.name == "Rotation":
            for n in node.body:
                if isinstance(n, ast.FunctionDef) and ast.get_docstring(n) is not None:
                    methods.add(n.name)
    return top, methods


def test_stub_is_installed_and_covers_every_public_name():
    assert STUB.exists() and STUB.with_name("py.typed").exists()
    top, methods = stub_names()
    for name in rot.__all__:
        if name not in ("Rotation", "goniometer"):
            assert name in top, name
    public = {n for n in dir(rot.Rotation) if not n.startswith("_")}
    assert public <= methods, public - methods
    for dunder in ("__mul__", "__pow__", "__getitem__", "__len__", "__bool__", "__iter__", "__reduce__"):
        assert dunder in methods


def test_help_shows_conventions():
    text = pydoc.render_doc(rot.Rotation.from_euler, renderer=pydoc.plaintext)
    for phrase in ("extrinsic", "intrinsic", "active", "scalar last", "degrees"):
        assert phrase in text.lower(), phrase
    assert "seq, angles, degrees=False" in text
    cls = pydoc.render_doc(rot.Rotation, renderer=pydoc.plaintext).lower()
    assert "applies ``q`` first" in cls and "scalar last" in cls
    assert "zero-copy" in (rot.transform.__doc__ or "").lower() or "in place" in (rot.transform.__doc__ or "")
