"""The type stubs, python/esg/_esg.pyi, against the native module they describe.

A stub is written by hand, so it can drift from the binding's ``#[pyo3(signature = …)]``: a renamed
parameter, a new keyword-only marker, a changed default. The reference here is the binding itself —
pyo3 gives every function and method a ``__text_signature__``, which ``inspect.signature`` reads — and
the stub is parsed with ``ast`` (not imported, so that what is compared is the file shipped).
"""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest

import esg
from esg import _esg

STUB = Path(__file__).resolve().parents[2] / "python" / "esg" / "_esg.pyi"


def _stub_tree() -> ast.Module:
    return ast.parse(STUB.read_text(encoding="utf-8"), filename=str(STUB))


def _is_overload(node: ast.FunctionDef) -> bool:
    return any(isinstance(d, ast.Name) and d.id == "overload" for d in node.decorator_list)


def _is_property(node: ast.FunctionDef) -> bool:
    return any(isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list)


def _stub_parameters(node: ast.FunctionDef) -> list[tuple[str, object, object]]:
    """(name, kind, default) of every parameter; default is ``inspect.Parameter.empty`` when there is
    none and ``...`` when the stub writes it so."""
    args = node.args
    positional = args.posonlyargs + args.args
    defaults = [inspect.Parameter.empty] * (len(positional) - len(args.defaults)) + [
        ast.literal_eval(d) for d in args.defaults
    ]
    kinds = [inspect.Parameter.POSITIONAL_ONLY] * len(args.posonlyargs) + [
        inspect.Parameter.POSITIONAL_OR_KEYWORD
    ] * len(args.args)
    out = list(zip((a.arg for a in positional), kinds, defaults))
    if args.vararg is not None:
        out.append((args.vararg.arg, inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.empty))
    for a, d in zip(args.kwonlyargs, args.kw_defaults):
        out.append((a.arg, inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.empty if d is None else ast.literal_eval(d)))
    if args.kwarg is not None:
        out.append((args.kwarg.arg, inspect.Parameter.VAR_KEYWORD, inspect.Parameter.empty))
    return out


def stub_defaults(name: str) -> dict[str, object]:
    """The defaults the stub writes for the module function ``name``, by parameter name (for the tests
    of defaults that pyo3 cannot show, e.g. ``verify``'s ``max_iterations``, which names a constant)."""
    (node,) = [n for n in _stub_tree().body if isinstance(n, ast.FunctionDef) and n.name == name]
    return {n: d for n, _, d in _stub_parameters(node) if d is not inspect.Parameter.empty}


def _binding_parameters(obj: object) -> list[tuple[str, object, object]]:
    return [(p.name, p.kind, p.default) for p in inspect.signature(obj).parameters.values()]


def _drop_receiver(params: list[tuple[str, object, object]]):
    return params[1:] if params and params[0][0] in ("self", "cls") else params


def _stubbed_callables():
    """(qualified name, the binding's object, the stub's definitions) of every function and every
    non-dunder method or constructor the stub declares; properties are attributes and are skipped."""
    found: dict[str, tuple[object, list[ast.FunctionDef]]] = {}
    for node in _stub_tree().body:
        if isinstance(node, ast.FunctionDef):
            found.setdefault(node.name, (getattr(_esg, node.name), []))[1].append(node)
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            cls = getattr(_esg, node.name)
            for item in node.body:
                if not isinstance(item, ast.FunctionDef) or _is_property(item):
                    continue
                if item.name == "__new__":
                    # the constructor's signature is the class's own
                    found.setdefault(f"{node.name}()", (cls, []))[1].append(item)
                elif not item.name.startswith("__"):
                    found.setdefault(f"{node.name}.{item.name}", (getattr(cls, item.name), []))[1].append(item)
    return sorted((name, obj, defs) for name, (obj, defs) in found.items())


STUBBED = _stubbed_callables()


def test_the_stub_declares_every_public_name_of_the_module():
    stub_all = next(
        ast.literal_eval(n.value)
        for n in _stub_tree().body
        if isinstance(n, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in n.targets)
    )
    public = {name for name in dir(_esg) if not name.startswith("_")} | {"__version__"}
    assert sorted(stub_all) == sorted(public)
    # the package re-exports all of them and adds only its Dask submodule
    assert sorted(set(esg.__all__) - {"sweep"}) == sorted(stub_all)
    # and every function the module has is among those compared below
    functions = {name for name in public if inspect.isbuiltin(getattr(_esg, name))}
    assert functions <= {name for name, _, _ in STUBBED}
    assert len(STUBBED) > 20


@pytest.mark.parametrize(("name", "binding", "stubs"), STUBBED, ids=[name for name, _, _ in STUBBED])
def test_stub_signature_equals_the_binding(name, binding, stubs):
    expected = _drop_receiver(_binding_parameters(binding))
    if len(stubs) == 1 and not _is_overload(stubs[0]):
        (stub,) = stubs
        got = _drop_receiver(_stub_parameters(stub))
        assert [(n, k) for n, k, _ in got] == [(n, k) for n, k, _ in expected]
        for (pname, _, stub_default), (_, _, binding_default) in zip(got, expected):
            assert (stub_default is inspect.Parameter.empty) == (binding_default is inspect.Parameter.empty), pname
            if stub_default is not ... and binding_default is not ...:
                assert stub_default == binding_default, pname
    else:
        # overloads narrow types and may move a parameter behind `*`; the names and their order are
        # the binding's in every one, and the last, catch-all overload is the binding's signature
        assert all(_is_overload(s) for s in stubs)
        for stub in stubs:
            assert [n for n, _, _ in _drop_receiver(_stub_parameters(stub))] == [n for n, _, _ in expected]
        assert _drop_receiver(_stub_parameters(stubs[-1])) == expected
