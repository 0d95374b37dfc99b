"""The law interface: what a guidance/autopilot law is to the engine.

A law is a subclass of :class:`Law` with

* ``name``: how scenarios and the command line call it (``[controller.<name>]``);
* ``Params``: a :class:`LawParams` model of its parameters, SI or degrees with units in
  the field names, validated when a scenario is read;
* ``tuning_parameters``: how many of those a designer tunes (the paper's comparison);
* ``diagnostics``: names of up to :data:`DIAG_SIZE` channels it reports each step (they
  land in ``history.csv`` under these names, in the units the names say);
* ``state_size``: how many floats of its own state it keeps across steps;
* ``step``: a numba ``@njit`` function with the signature of :data:`LAW_SIGNATURE`::

      status = step(obs, params, state, tables, cmd_deg, diag)

  ``obs`` (read only) is the observation (:class:`smigc.laws.observation.OBS`, model
  units), ``params`` the vector :meth:`Law.pack` made, ``state`` the law's own state
  (updated in place; :meth:`Law.initial_state` at the start), ``tables`` the packed
  aerodynamic tables of the nominal model (for laws that invert the model, e.g. with
  :func:`smigc.f16.control_derivatives.lift_coefficient`), ``cmd_deg`` (3) receives the surface
  commands (aileron, elevator, rudder) in degrees, ``diag`` (:data:`DIAG_SIZE`) receives
  the diagnostics. It returns :data:`smigc.status.OK`, or the code of the reason it
  cannot go on (``smigc.status.SINGULAR``, ``smigc.status.TARGET_ABEAM``, or a code of its
  own from ``smigc.status.LAW_CUSTOM`` up, named in ``stop_reasons``).

The engine calls ``step`` through a first-class function pointer, so one compiled loop
flies every law and a new law compiles only its own step.
"""

from __future__ import annotations

import difflib
import inspect
import typing
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numba import njit, types
from numba.core.dispatcher import Dispatcher
from pydantic import BaseModel, ConfigDict, ValidationError

from smigc import status as st
from smigc.config_base import error_text, merge_union_errors
from smigc.laws.numba_cache import enable_module_keyed_cache

DIAG_SIZE = 8
"""Most diagnostic channels a law may report."""

_VEC = types.float64[::1]
TABLES_TYPE = types.Array(types.float64, 1, "C", readonly=True)
"""The packed tables are read-only."""
LAW_SIGNATURE = types.int64(_VEC, _VEC, _VEC, TABLES_TYPE, _VEC, _VEC)
"""``int64(obs, params, state, tables, cmd_deg, diag)``, C-contiguous float64 vectors (tables read-only)."""
LAW_FUNCTION = types.FunctionType(LAW_SIGNATURE)
"""The numba type of a law's step as the engine receives it."""


class LawError(ValueError):
    """A law that cannot be found, imported, validated or compiled (one-line message)."""


class LawParams(BaseModel):
    """Base of every law's parameter model: frozen, unknown keys rejected, finite numbers."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


@dataclass(frozen=True)
class LawOutput:
    """One step's result from :meth:`Law.step_once`: surface commands (deg) and diagnostics."""

    aileron_deg: float
    elevator_deg: float
    rudder_deg: float
    diagnostics: dict[str, float]
    status: int = st.OK


def _flatten(value: Any, out: list[float]) -> None:
    if isinstance(value, BaseModel):
        for name in type(value).model_fields:
            _flatten(getattr(value, name), out)
    elif isinstance(value, (list, tuple)):
        for v in value:
            _flatten(v, out)
    elif isinstance(value, (bool, int, float)):
        out.append(float(value))
    else:
        raise TypeError(f"cannot pack {value!r} into a law's parameter vector; override Law.pack")


class Law:
    """Base class of every law (see the module docstring for the contract)."""

    name: ClassVar[str] = ""
    Params: ClassVar[type[LawParams]] = LawParams
    tuning_parameters: ClassVar[int] = 0
    search_space: ClassVar[dict[str, tuple[float, float, bool]]] = {}
    """What ``smigc tune`` varies by default: ``{parameter: (low, high, log)}``; a vector
    parameter's element is named ``name[i]``. Empty: the law must be given ``--param``."""
    diagnostics: ClassVar[tuple[str, ...]] = ()
    diagnostic_units: ClassVar[tuple[str, ...]] = ()
    state_size: ClassVar[int] = 0
    stop_reasons: ClassVar[dict[int, str]] = {}
    description: ClassVar[str] = ""

    def __init__(self, params: LawParams | dict | None = None, /, **values: Any):
        cls = type(self)
        check_law_class(cls)
        if isinstance(params, cls.Params) and not values:
            self._params = params
            return
        data = dict(params.model_dump() if isinstance(params, BaseModel) else (params or {}))
        data.update(values)
        check_numbers(cls.Params, data, f"controller.{cls.name}")
        try:
            self._params = cls.Params(**data)
        except ValidationError as exc:
            raise LawError(format_params_error(exc, f"controller.{cls.name}", cls.Params)) from None

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "_params" and "_params" not in self.__dict__:
            object.__setattr__(self, name, value)
            return
        raise AttributeError(f"{type(self).__name__} is frozen: make a new law with the parameters you want")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"{type(self).__name__} is frozen")

    @property
    def params(self) -> LawParams:
        """The validated parameters."""
        return self._params

    def __getattr__(self, item: str) -> Any:
        params = self.__dict__.get("_params")
        if params is not None and item in type(params).model_fields:
            return getattr(params, item)
        raise AttributeError(f"{type(self).__name__!s} has no attribute {item!r}")

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={v!r}" for k, v in self._params.model_dump().items())
        return f"{type(self).__name__}({fields})"

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.params == self.params

    def __hash__(self) -> int:
        return hash((type(self), self.params))

    def pack(self) -> np.ndarray:
        """The parameter vector the step receives: the fields of ``Params`` flattened in order.

        Override it when the step wants other units (e.g. radians) or derived values.
        """
        out: list[float] = []
        _flatten(self._params, out)
        return np.asarray(out, dtype=np.float64)

    def initial_state(self) -> np.ndarray:
        """The law's state before its first step (zeros of ``state_size``)."""
        return np.zeros(type(self).state_size)

    def warnings(self, step_s: float) -> list[str]:
        """Warnings about these parameters at this controller step (valid but risky)."""
        return []

    @classmethod
    def compiled_step(cls) -> Dispatcher:
        """The step compiled for :data:`LAW_SIGNATURE` (cached by numba where it can be)."""
        cached = cls.__dict__.get("_compiled")
        if cached is not None:
            return cached
        check_law_class(cls)
        fn = inspect.getattr_static(cls, "step")
        if isinstance(fn, staticmethod):
            fn = fn.__func__
        if not isinstance(fn, Dispatcher):
            fn = njit(fn)
            enable_module_keyed_cache(fn)
        try:
            if tuple(LAW_SIGNATURE.args) not in fn.overloads:  # (@njit(LAW_SIGNATURE) compiled it, then froze)
                fn.compile(LAW_SIGNATURE)
        except Exception as exc:  # numba raises many kinds; all mean "does not compile"
            raise LawError(f"law '{cls.name}': its step does not compile: {first_line(exc)}") from None
        cls._compiled = fn
        return fn

    def step_once(
        self, obs: np.ndarray, state: np.ndarray | None = None, tables: np.ndarray | None = None
    ) -> tuple[LawOutput, np.ndarray]:
        """One step from Python, for tests and for composing loops of your own.

        Returns the output and the new state; nothing passed in is modified.
        """
        from smigc.f16.tables import packed_tables

        obs = np.ascontiguousarray(obs, dtype=np.float64).copy()
        new_state = np.ascontiguousarray(self.initial_state() if state is None else state, dtype=np.float64).copy()
        T = packed_tables() if tables is None else tables
        if T.flags.writeable:
            T = T.copy()
            T.setflags(write=False)
        cmd = np.zeros(3)
        diag = np.full(DIAG_SIZE, np.nan)
        code = int(type(self).compiled_step()(obs, self.pack(), new_state, T, cmd, diag))
        names = type(self).diagnostics
        out = LawOutput(
            float(cmd[0]), float(cmd[1]), float(cmd[2]), {n: float(diag[i]) for i, n in enumerate(names)}, code
        )
        return out, new_state

    @classmethod
    def parameter_table(cls) -> list[tuple[str, str, str]]:
        """(name, default, description) of each parameter, for ``smigc laws``."""
        rows = []
        for name, field in cls.Params.model_fields.items():
            default = field.get_default(call_default_factory=True)
            rows.append((name, _fmt(default), field.description or ""))
        return rows


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return str(value)


def _annotation_types(annotation: Any) -> set:
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _annotation_types(typing.get_args(annotation)[0])
    if origin is typing.Literal:
        return {type(a) for a in typing.get_args(annotation)}
    if origin is None:
        return {annotation}
    out: set = set()
    for arg in typing.get_args(annotation):
        if arg is not Ellipsis:
            out |= _annotation_types(arg)
    return out


def _offending(value: Any, text_ok: bool, bool_ok: bool) -> Any:
    if isinstance(value, (list, tuple)):
        for v in value:
            bad = _offending(v, text_ok, bool_ok)
            if bad is not None:
                return bad
        return None
    if isinstance(value, str) and not text_ok:
        return value
    if isinstance(value, bool) and not bool_ok:
        return value
    return None


def check_numbers(params_cls: type[LawParams], data: dict, prefix: str) -> None:
    """Numbers must be numbers: a quoted ``"0.01"`` or ``true`` for a number is rejected, naming the field."""
    for key, value in data.items():
        field = params_cls.model_fields.get(key)
        if field is None:
            continue
        kinds = _annotation_types(field.annotation)
        if Any in kinds or object in kinds:
            continue
        bad = _offending(value, str in kinds, bool in kinds)
        if bad is not None:
            raise LawError(f"{prefix}.{key}: expected a number, got {bad!r} (numbers must be numbers)")


def first_line(exc: BaseException) -> str:
    """The first informative line of an exception's message (numba's are long)."""
    skip = ("Failed in nopython mode pipeline", "Failed in object mode pipeline", "")
    for line in str(exc).splitlines():
        line = line.strip()
        if line and not any(line.startswith(s) for s in skip if s):
            return line[:200]
    return type(exc).__name__


def format_params_error(exc: ValidationError, prefix: str, params: type[BaseModel] | None = None) -> str:
    """One line naming the first invalid parameter as ``prefix.field``, and the value given.

    An unknown parameter lists ``params``' fields (the law's parameters) and the nearest one.
    """
    err = merge_union_errors(exc.errors())[0]
    parts = list(err["loc"])
    element = parts and isinstance(parts[-1], int)
    if element and err["type"] == "missing":
        parts = parts[:-1]
    loc = ".".join(str(p) for p in parts)
    where = f"{prefix}.{loc}" if loc else prefix
    if err["type"] == "extra_forbidden":
        return f"{where}: {unknown_parameter_message(params, str(parts[-1]) if parts else '', prefix)}"
    if element and err["type"] == "missing":
        return f"{where}: too few values (expected {_tuple_len(err)} values)"
    return f"{where}: {err['msg'] if err['type'] == 'union_merged' else error_text(err)}"


def unknown_parameter_message(params: type[BaseModel] | None, key: str, prefix: str) -> str:
    """Why ``key`` is not a parameter: the law's parameters (``[prefix]``) and the nearest one."""
    if params is None:
        return "unknown parameter"
    names = list(params.model_fields)
    if not names:
        return f"unknown parameter; [{prefix}] takes no parameters"
    msg = f"unknown parameter; parameters of [{prefix}]: {', '.join(names)}"
    near = difflib.get_close_matches(key, names, n=1, cutoff=0.5)
    return msg + (f" (did you mean `{near[0]}`?)" if near else "")


def _tuple_len(err: dict) -> str:
    loc = err["loc"]
    return str(loc[-1] + 1) if loc and isinstance(loc[-1], int) else "more"


def check_law_class(cls: type) -> None:
    """Raise :class:`LawError` unless ``cls`` is a complete law class."""
    if not (isinstance(cls, type) and issubclass(cls, Law)):
        raise LawError(f"{cls!r} is not a law: it must subclass smigc.laws.Law")
    name = getattr(cls, "name", "")
    label = f"law '{name or cls.__name__}'"
    if not isinstance(name, str) or not name or any(c.isspace() for c in name) or ":" in name:
        raise LawError(f"{label}: `name` must be a non-empty string without spaces or ':'")
    if not (isinstance(cls.Params, type) and issubclass(cls.Params, LawParams)):
        raise LawError(f"{label}: `Params` must subclass smigc.laws.LawParams")
    if not isinstance(cls.tuning_parameters, int) or cls.tuning_parameters < 0:
        raise LawError(f"{label}: `tuning_parameters` must be a whole number >= 0")
    diags = cls.diagnostics
    if not isinstance(diags, tuple) or len(diags) > DIAG_SIZE or not all(isinstance(d, str) for d in diags):
        raise LawError(f"{label}: `diagnostics` must be a tuple of at most {DIAG_SIZE} names")
    if not isinstance(cls.state_size, int) or cls.state_size < 0:
        raise LawError(f"{label}: `state_size` must be a whole number >= 0")
    try:
        fn = inspect.getattr_static(cls, "step")
    except AttributeError:
        raise LawError(f"{label}: it has no `step` function") from None
    if isinstance(fn, staticmethod):
        fn = fn.__func__
    if not callable(fn):
        raise LawError(f"{label}: `step` must be a function")
    for code in cls.stop_reasons:
        if not isinstance(code, int) or code < st.LAW_CUSTOM:
            raise LawError(f"{label}: its own stop codes must be integers >= {st.LAW_CUSTOM}")
