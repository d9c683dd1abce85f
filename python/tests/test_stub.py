"""The type stub (trunkfes/__init__.pyi) against the compiled module: the same public names, the
same parameters (names, order, keyword-only, which have defaults), and a docstring on every
function, class, method and property of the module."""
import ast
import re
from pathlib import Path

import pytest

import trunkfes as tf
from trunkfes import _trunkfes

STUB = Path(tf.__file__).with_name("__init__.pyi")
ALIASES = {"FloatArray", "BoolArray", "Pose", "Progress"}  # the stub's own type aliases


def stub_tree():
    assert STUB.is_file(), f"no stub beside the package: {STUB}"
    return ast.parse(STUB.read_text())


def stub_parameters(fn):
    """(name, has_default) of a stub function's parameters, '*' marking keyword-only ones; no self."""
    a = fn.args
    positional = a.posonlyargs + a.args
    firsts = len(positional) - len(a.defaults)
    out = [(p.arg, i >= firsts) for i, p in enumerate(positional)]
    if a.kwonlyargs:
        out.append(("*", False))
        out += [(p.arg, d is not None) for p, d in zip(a.kwonlyargs, a.kw_defaults)]
    return [p for p in out if p[0] != "self"]


def split_top_level(text):
    depth, item, items = 0, "", []
    for ch in text:
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            items.append(item.strip())
            item = ""
        else:
            item += ch
    if item.strip():
        items.append(item.strip())
    return items


def module_parameters(obj, name):
    """(name, has_default) from pybind11's signature line: the first line of the docstring."""
    first = obj.__doc__.splitlines()[0]
    m = re.match(re.escape(name) + r"\((.*)\) -> ", first)
    assert m, f"{name}: no signature line in {first!r}"
    out = []
    for item in split_top_level(m.group(1)):
        if item == "*":
            out.append(("*", False))
            continue
        out.append((item.split(":")[0].strip(), "=" in item))
    return [p for p in out if p[0] != "self"]


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_the_stub_has_every_public_name_and_no_other():
    tree = stub_tree()
    stubbed = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stubbed.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            stubbed.add(node.target.id)
        elif isinstance(node, ast.Assign):
            stubbed |= {t.id for t in node.targets} - ALIASES
    assert public(stubbed) == public(dir(_trunkfes))
    assert "__version__" in stubbed and tf.__version__ == _trunkfes.__version__


def test_every_function_and_method_has_the_stub_parameters():
    checked = 0
    for node in stub_tree().body:
        if isinstance(node, ast.FunctionDef):
            assert stub_parameters(node) == module_parameters(getattr(_trunkfes, node.name), node.name), node.name
            checked += 1
        elif isinstance(node, ast.ClassDef):
            cls = getattr(_trunkfes, node.name)
            members = {}
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    members[item.name] = item
            is_property = {n for n, f in members.items()
                           if any(isinstance(d, ast.Name) and d.id == "property" for d in f.decorator_list)}
            if issubclass(cls, Exception):
                continue
            assert public(members) == public(vars(cls)), node.name
            for name, fn in members.items():
                attr = vars(cls)[name]
                if name in is_property:
                    assert isinstance(attr, property), f"{node.name}.{name} is not a property"
                elif name == "__init__":
                    assert stub_parameters(fn) == module_parameters(attr, "__init__"), node.name
                else:
                    assert stub_parameters(fn) == module_parameters(attr, name), f"{node.name}.{name}"
                checked += 1
    assert checked > 35


def doc_of(obj):
    """A docstring without pybind11's signature lines."""
    return "\n".join(line for line in (obj.__doc__ or "").splitlines() if not re.match(r"^\w+\(.*\) -> ", line)).strip()


@pytest.mark.parametrize("name", sorted(public(dir(_trunkfes))))
def test_every_public_name_is_documented(name):
    obj = getattr(_trunkfes, name)
    if isinstance(obj, str):
        return
    assert doc_of(obj), f"{name} has no docstring"
    if isinstance(obj, type) and not issubclass(obj, Exception):
        for member, attr in vars(obj).items():
            if member.startswith("_") and member != "__init__":
                continue
            assert doc_of(attr), f"{name}.{member} has no docstring"
