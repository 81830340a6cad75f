"""The stub `_rot.pyi` matches the runtime: every class and function, and
every method's parameters (names, kinds, defaults)."""

import ast
import inspect
import pathlib

import pytest

import rot
from rot import _rot

STUB = pathlib.Path(rot.__file__).with_name("_rot.pyi")
TREE = ast.parse(STUB.read_text())


def _params(fn: ast.FunctionDef, drop_self: bool):
    a = fn.args
    pos = a.posonlyargs + a.args
    defaults = [None] * (len(pos) - len(a.defaults)) + a.defaults
    out = [(p.arg, "pos", ast.unparse(d) if d is not None else None) for p, d in zip(pos, defaults)]
    out += [(p.arg, "kw", ast.unparse(d) if d is not None else None) for p, d in zip(a.kwonlyargs, a.kw_defaults)]
    if drop_self and out and out[0][0] in ("self", "cls"):
        out = out[1:]
    return out


def _runtime(obj):
    sig = inspect.signature(obj)
    out = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls", "$self", "$cls"):
            continue
        kind = "kw" if p.kind is p.KEYWORD_ONLY else "pos"
        d = None if p.default is p.empty else repr(p.default).replace("'", '"')
        out.append((p.name, kind, d))
    return out


def _norm(ps):
    return [(n, k, None if d is None else d.replace("'", '"')) for n, k, d in ps]


def stub_entries():
    for node in TREE.body:
        if isinstance(node, ast.FunctionDef):
            yield node.name, None, node
        if isinstance(node, ast.ClassDef):
            last = {}
            for n in node.body:
                if isinstance(n, ast.FunctionDef) and not any(
                    isinstance(d, ast.Name) and d.id in ("overload", "property") for d in n.decorator_list
                ):
                    last[n.name] = n
            for name, n in last.items():
                yield node.name, name, n


ENTRIES = list(stub_entries())


@pytest.mark.parametrize("owner, name, node", ENTRIES, ids=[f"{o}.{n}" if n else o for o, n, _ in ENTRIES])
def test_stub_signature_matches_runtime(owner, name, node):
    if name is None:
        obj = getattr(_rot, owner)
        assert obj is not None
        drop = False
    else:
        cls = getattr(_rot, owner)
        if name.startswith("__") and name != "__init__":
            return  # slot wrappers carry no text signature
        obj = cls if name == "__init__" else getattr(cls, name)
        drop = True
    try:
        got = _runtime(obj)
    except (TypeError, ValueError):
        pytest.skip("no runtime signature")
    assert _norm(got) == _norm(_params(node, drop)), f"{owner}.{name}"


def test_every_public_name_is_in_the_stub():
    classes = {n.name: n for n in TREE.body if isinstance(n, ast.ClassDef)}
    funcs = {n.name for n in TREE.body if isinstance(n, ast.FunctionDef)}
    for name in dir(_rot):
        obj = getattr(_rot, name)
        if name.startswith("_"):
            continue
        if inspect.isclass(obj):
            assert name in classes, name
            members = {n.name for n in classes[name].body if isinstance(n, ast.FunctionDef)}
            public = {m for m in vars(obj) if not m.startswith("_")}
            assert public <= members, (name, public - members)
        elif callable(obj):
            assert name in funcs, name
