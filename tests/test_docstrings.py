"""Every public function and method documents its arguments, in one style (Google's).

In the spirit of python-control's check that every argument is documented: for each module of
``pneumatic_gym`` and ``agents``, the public callables are the functions and classes of its
``__all__`` defined in that module (a module without ``__all__``: its names without a leading
underscore), and the public methods each such class defines itself (dunder methods skipped,
except ``__init__``). Every parameter but ``self``/``cls`` (and a private ``_name``, such as a
dataclass's internal state field) must be an entry ``name:`` (or
``name (type):``; ``args:``/``*args:``, ``kwargs:``/``**kwargs:``; several names on one line as
``a, b: …``) of an ``Args:`` or ``Attributes:`` section. The parameters of ``__init__`` (also a
dataclass's generated one) may be documented in the class docstring or in ``__init__``'s.

An override may inherit its documentation: a parameter counts as documented when the same-named
method of a base class (walking the MRO) documents it, e.g. ``act`` of an ``EpisodicAgent``,
``step``/``reset`` of a Gymnasium env; a base outside this project may document it in Sphinx
style (``:param name:``), as stable-baselines3 does.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import pkgutil
import re
from collections.abc import Callable, Iterator
from types import ModuleType
from typing import Any

import pytest

import agents
import pneumatic_gym

#: Temporary allow-list: modules whose arguments are not documented yet. Their check is skipped,
#: with the count of what is left (and a reminder to remove a module from here once it passes).
#: Empty it, then delete it.
NOT_YET: set[str] = set()
NOT_YET_REASON = "arguments not yet documented"

#: modules that need an optional extra to import: skipped per test without it
OPTIONAL = {
    "agents.rl.cross_trial": "stable_baselines3",
    "agents.rl.ppo": "stable_baselines3",
    "agents.rl.sac": "stable_baselines3",
    "agents.rl.td3": "stable_baselines3",
    "agents.rl.sb3": "stable_baselines3",
    "pneumatic_gym.sb3": "stable_baselines3",
}
OURS = ("pneumatic_gym", "agents")

SECTION = re.compile(r"^(?P<indent>[ \t]*)(?:Args|Attributes):[ \t]*$")
#: an entry: ``name:``, ``*args:``, ``a, b, c:`` or ``name (type):``, then a space or the line end
ENTRY = re.compile(
    r"^(?P<names>\*{0,2}\w+(?:[ \t]*,[ \t]*\*{0,2}\w+)*)[ \t]*(?:\([^)]*\))?:(?:\s|$)"
)
SPHINX_PARAM = re.compile(r":param\s+(?:[^:]*\s)?\*{0,2}(\w+)\s*:")


def _raise(name: str) -> None:
    raise ImportError(f"cannot import the package {name}")


def _module_names() -> list[str]:
    """Every module of the two packages, the packages included (found without importing the
    leaf modules, so an optional extra is needed only by the test of its module)."""
    names = []
    for pkg in (pneumatic_gym, agents):
        names.append(pkg.__name__)
        names += [
            m.name for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + ".", onerror=_raise)
        ]
    return sorted(names)


MODULES = _module_names()
#: run as ``python -m``: importing one runs the command (it defines no callables)
SCRIPTS = [m for m in MODULES if m.rsplit(".", 1)[-1] == "__main__"]


def _import(name: str) -> ModuleType:
    if name in OPTIONAL:
        pytest.importorskip(OPTIONAL[name])
    return importlib.import_module(name)


def _unwrap(obj: Any) -> Any:
    """The Python function under a staticmethod/classmethod, a numba dispatcher or a
    ``functools.wraps`` decorator."""
    obj = getattr(obj, "__func__", obj)
    obj = getattr(obj, "py_func", obj)
    return inspect.unwrap(obj) if callable(obj) else obj


def documented(doc: str | None, sphinx: bool = False) -> set[str]:
    """The parameter names a docstring documents in its ``Args:``/``Attributes:`` sections
    (and, with ``sphinx``, as ``:param name:``)."""
    if not doc:
        return set()
    lines = inspect.cleandoc(doc).splitlines()
    names: set[str] = set()
    for i, line in enumerate(lines):
        head = SECTION.match(line)
        if not head:
            continue
        indent = len(head["indent"].expandtabs())
        entry_indent = None
        for body in lines[i + 1 :]:
            if not body.strip():
                continue
            ind = len(body) - len(body.lstrip())
            if ind <= indent:
                break
            if entry_indent is None:
                entry_indent = ind
            if ind == entry_indent and (m := ENTRY.match(body.strip())):
                names |= {n.strip().lstrip("*") for n in m["names"].split(",")}
    if sphinx:
        names |= set(SPHINX_PARAM.findall(doc))
    return names


def has_section(doc: str | None) -> bool:
    return bool(doc) and any(SECTION.match(x) for x in inspect.cleandoc(doc).splitlines())


def _ours(obj: Any) -> bool:
    return getattr(obj, "__module__", "").split(".")[0] in OURS


def _params(fn: Callable[..., Any]) -> list[str]:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):  # pragma: no cover - a builtin
        return []
    # a private parameter (a dataclass's internal state field) is no part of the interface
    return [p for p in sig.parameters if p not in ("self", "cls") and not p.startswith("_")]


def _public(module: ModuleType) -> Iterator[tuple[str, Any]]:
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    for name in names:
        obj = getattr(module, name)
        fn = _unwrap(obj)
        if (inspect.isfunction(fn) or inspect.isclass(fn)) and (fn.__module__ == module.__name__):
            yield name, fn


def _methods(cls: type) -> Iterator[tuple[str, Callable[..., Any]]]:
    """The public methods ``cls`` defines itself, and its ``__init__`` (its own or a
    dataclass's; not a Protocol's placeholder)."""
    for name, attr in vars(cls).items():
        if name.startswith("_") and name != "__init__":
            continue
        fn = _unwrap(attr)
        if inspect.isfunction(fn) and fn.__qualname__ == f"{cls.__qualname__}.{name}":
            yield name, fn


def _method_docs(cls: type, name: str) -> tuple[set[str], bool]:
    """(names documented for method ``name`` of ``cls`` by it or a base, any section)."""
    names: set[str] = set()
    section = False
    for base in cls.__mro__:
        docs = []
        if name in vars(base):
            docs.append(getattr(_unwrap(vars(base)[name]), "__doc__", None))
        if name == "__init__" and base is not object:
            docs.append(base.__doc__)
        for doc in docs:
            names |= documented(doc, sphinx=not _ours(base))
            section = section or has_section(doc)
    return names, section


def undocumented(module: ModuleType) -> tuple[int, list[str], list[str]]:
    """(how many public callables ``module`` has, its undocumented ``callable(parameter)``s, the
    callables with parameters but no ``Args:``/``Attributes:`` section, own or inherited)."""
    missing: list[str] = []
    no_section: list[str] = []
    count = 0

    def check(label: str, params: list[str], names: set[str], section: bool) -> None:
        gaps = [p for p in params if p not in names]
        if gaps and not section:
            no_section.append(label)
        missing.extend(f"{label}({p})" for p in gaps)

    for name, obj in _public(module):
        count += 1
        if inspect.isfunction(obj):
            check(name, _params(obj), documented(obj.__doc__), has_section(obj.__doc__))
            continue
        for meth, fn in _methods(obj):
            count += meth != "__init__"  # the constructor is counted with its class
            label = f"{name}.{meth}" if meth != "__init__" else f"{name}(constructor)"
            check(label, _params(fn), *_method_docs(obj, meth))
    return count, missing, no_section


@pytest.mark.parametrize("name", [m for m in MODULES if m not in SCRIPTS])
def test_every_argument_is_documented(name: str) -> None:
    module = _import(name)
    _, missing, no_section = undocumented(module)
    if name in NOT_YET:
        if not missing:
            pytest.skip(f"{name} documents every argument now: remove it from NOT_YET")
        pytest.skip(f"{name}: {NOT_YET_REASON} ({len(missing)} undocumented parameters left)")
    message = f"{name}: {len(missing)} undocumented (callable, parameter):\n  " + "\n  ".join(
        missing
    )
    if no_section:
        message += "\nwith no Args:/Attributes: section at all: " + ", ".join(no_section)
    assert not missing, message


@pytest.mark.parametrize("name", MODULES)
def test_every_module_has_a_docstring(name: str) -> None:
    spec = importlib.util.find_spec(name)
    assert spec is not None and spec.origin is not None
    with open(spec.origin, encoding="utf-8") as f:
        tree = ast.parse(f.read())
    doc = ast.get_docstring(tree)
    assert doc and doc.strip(), f"{name} ({spec.origin}) has no module docstring"


def test_the_allow_list_names_real_modules() -> None:
    stale = sorted(NOT_YET - set(MODULES))
    assert not stale, f"NOT_YET names modules that do not exist: {stale}"


def test_the_parser_reads_google_sections() -> None:
    doc = """Summary.

    Args:
        x: position [m], float[B]; a colon: inside is fine.
        y (float): with a type.
        wavelet, level, mode: W*'s settings.
        *args: passed on.
        **kwargs: passed on
            over two lines, with: a colon.

    Returns:
        z: not an argument.
    """
    assert documented(doc) == {"x", "y", "wavelet", "level", "mode", "args", "kwargs"}
    assert documented("Summary.\n\nx: not in a section.") == set()
    assert documented(":param a: sphinx", sphinx=True) == {"a"}
    assert has_section(doc) and not has_section("Summary only.")
