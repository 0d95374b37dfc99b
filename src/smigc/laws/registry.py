"""Finding laws: built-ins by name, a user's law by ``module:Class`` or ``path/file.py:Class``,
and installed packages' laws through the entry-point group ``smigc.laws``.
"""

from __future__ import annotations

import ast
import difflib
import functools
import hashlib
import importlib
import importlib.util
import os
import sys
from importlib.metadata import entry_points
from pathlib import Path

from smigc.laws.interface import Law, LawError, check_law_class, first_line
from smigc.laws.numba_cache import module_keyed_caching

ENTRY_POINT_GROUP = "smigc.laws"

BUILTIN: dict[str, str] = {
    "smigc": "smigc.laws.smigc:SMIGC",
    "ppg-di": "smigc.laws.ppg_di:PPGDI",
    "smigc-sta": "smigc.laws.smigc_sta:SMIGCSTA",
    "smigc-ep": "smigc.laws.smigc_ep:SMIGCEP",
}
"""Built-in laws: name -> ``module:Class``."""

ALIASES = {"ppg_di": "ppg-di", "smigc_sta": "smigc-sta"}
"""Spellings accepted for built-in names (TOML tables written before names had dashes)."""


@functools.lru_cache(maxsize=1)
def _entry_point_laws() -> dict[str, str]:
    """Installed laws (read once per process: scanning the entry points takes milliseconds)."""
    found = {}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        found.setdefault(ep.name, ep.value)
    return found


def known_laws() -> dict[str, str]:
    """Every law found by name: the built-ins, then the installed entry points."""
    return dict(_known())


@functools.lru_cache(maxsize=1)
def _known() -> tuple[tuple[str, str], ...]:
    laws = dict(BUILTIN)
    for name, target in _entry_point_laws().items():
        laws.setdefault(name, target)
    return tuple(laws.items())


def _load_file(path: Path, spec: str):
    if not path.is_file():
        raise LawError(f"law '{spec}': no such file {path}")
    digest = hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:10]
    module_name = f"smigc_user_law_{path.stem}_{digest}"
    if module_name in sys.modules:
        return sys.modules[module_name]
    module_spec = importlib.util.spec_from_file_location(module_name, path)
    if module_spec is None or module_spec.loader is None:
        raise LawError(f"law '{spec}': {path} is not a Python file")
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[module_name] = module
    try:
        with module_keyed_caching(module_name):
            module_spec.loader.exec_module(module)
    except Exception as exc:
        del sys.modules[module_name]
        raise LawError(f"law '{spec}': {path} does not import: {type(exc).__name__}: {first_line(exc)}") from None
    return module


def _is_file(where: str) -> bool:
    """Whether the part before ``:Class`` names a file (``x.py``, ``dir/x``) rather than a module."""
    return where.endswith(".py") or "/" in where or "\\" in where


def resolve_law_spec(spec: str, folder: str | Path) -> str:
    """``spec`` with a relative ``path/file.py`` made absolute from ``folder`` (a scenario file's folder).

    A scenario file names its law's file relative to itself, so that the file and its law travel
    together; built-in names, installed names, ``module:Class`` and absolute or ``~`` paths are
    returned as they are.
    """
    if not isinstance(spec, str):
        return spec
    where, sep, attr = spec.strip().rpartition(":")
    if not sep or not where or not _is_file(where):
        return spec
    path = Path(where).expanduser()
    if path.is_absolute():
        return spec
    return f"{os.path.normpath(Path(folder).absolute() / path)}:{attr}"


def law_code(spec: str) -> str | None:
    """The code that naming ``spec`` imports and runs, for telling the user before it runs.

    ``"file /abs/path/law.py"`` or ``"module 'pkg.laws'"``; None for a built-in or installed
    law's name (code already installed).
    """
    if not isinstance(spec, str):
        return None
    where, sep, _ = spec.strip().rpartition(":")
    if not sep or not where:
        return None
    if _is_file(where):
        return f"file {Path(where).expanduser().absolute()}"
    return f"module '{where}'"


def _load_target(target: str, spec: str) -> type[Law]:
    where, sep, attr = target.rpartition(":")
    if not sep or not where or not attr:
        raise LawError(f"law '{spec}': expected a name, 'module:Class' or 'path/to/file.py:Class'")
    if _is_file(where):
        module = _load_file(Path(where).expanduser(), spec)
    else:
        try:
            module = importlib.import_module(where)
        except Exception as exc:
            raise LawError(
                f"law '{spec}': module '{where}' does not import: {type(exc).__name__}: {first_line(exc)}"
            ) from None
    try:
        cls = getattr(module, attr)
    except AttributeError:
        raise LawError(f"law '{spec}': '{where}' has no '{attr}'") from None
    try:
        check_law_class(cls)
    except LawError as exc:
        raise LawError(f"law '{spec}': {exc}") from None
    return cls


def law_class(spec: str | type[Law] | Law) -> type[Law]:
    """The law class named by ``spec`` (a name, ``module:Class``, ``file.py:Class``, a class or an instance).

    Raises :class:`~smigc.laws.LawError` with one line naming the law when it cannot be had.
    """
    if isinstance(spec, Law):
        return type(spec)
    if isinstance(spec, type):
        check_law_class(spec)
        return spec
    if not isinstance(spec, str) or not spec.strip():
        raise LawError(f"a law is named by a string, a Law class or a Law instance, got {spec!r}")
    spec = spec.strip()
    name = ALIASES.get(spec, spec)
    if ":" in name:
        return _load_target(name, spec)
    laws = dict(_known())
    if name not in laws:
        raise LawError(_unknown_law_message(spec, list(laws)))
    return _load_target(laws[name], spec)


def _unknown_law_message(spec: str, known: list[str]) -> str:
    """Why ``spec`` (without ``:``) names no law: a file or module without its class, or a misspelt name."""
    if _is_file(spec):
        path = Path(spec).expanduser()
        if not path.is_file():
            return f"law '{spec}': no such file {path} (a law in a file is named 'path/to/file.py:Class')"
        classes = _law_classes_in(path)
        found = f"; classes in {path.name}: {', '.join(classes)}" if classes else ""
        near = f" (did you mean '{spec}:{classes[0]}'?)" if len(classes) == 1 else ""
        return f"law '{spec}': name the class too, 'path/to/file.py:Class'{found}{near}"
    if "." in spec and all(part.isidentifier() for part in spec.split(".")):
        return f"unknown law '{spec}'; a law in a module is named 'module:Class' (e.g. '{spec}:MyLaw'); known: " + (
            ", ".join(known)
        )
    lower = {name.lower(): name for name in known}
    close = [lower[spec.lower()]] if spec.lower() in lower else difflib.get_close_matches(spec.lower(), known, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"unknown law '{spec}'{hint}; known: {', '.join(known)}"


def _law_classes_in(path: Path) -> list[str]:
    """The classes a law file defines that look like laws (read, not run: a suggestion runs no code)."""
    try:
        tree = ast.parse(path.read_text(), filename=str(path))
    except (OSError, SyntaxError, UnicodeDecodeError, ValueError):
        return []
    classes = [node for node in tree.body if isinstance(node, ast.ClassDef)]
    laws = [
        c.name
        for c in classes
        if any("Law" in ast.unparse(b) and "Params" not in ast.unparse(b) for b in c.bases)
        or any(isinstance(n, ast.Assign) and any(getattr(t, "id", "") == "step" for t in n.targets) for n in c.body)
    ]
    return laws or [c.name for c in classes if not c.name.endswith("Params")]


def make_law(spec: str | type[Law] | Law, params: dict | None = None) -> Law:
    """An instance of the law named by ``spec`` with ``params`` (a ``[controller.<name>]`` table)."""
    if isinstance(spec, Law) and not params:
        return spec
    cls = law_class(spec)
    return cls(params or {})


def canonical_name(name: str) -> str:
    """A built-in law's name from any accepted spelling (``ppg_di`` -> ``ppg-di``)."""
    return ALIASES.get(name, name)
