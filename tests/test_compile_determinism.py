"""No compiled kernel may let its results depend on how it was compiled.

A value-changing fast-math flag makes a kernel's roundings depend on what LLVM could see when it
compiled it: whether a callee was inlined, or came from numba's cache as object code. With
"arcp" on the F-16 kernels (smigc <= 0.4.1), a process that compiled the kernels flew the
paper run differently from later processes that loaded them (1e-16 at the first step, 1e-10
after 130 s, a departure in severe turbulence): a seed did not give the same flight on two
machines, nor a Dask worker the same engagement as the client. Only "nsz" (the sign of a
zero) is safe; the check covers every dispatcher of every smigc module.
"""

from __future__ import annotations

import importlib
import pkgutil

from numba.core.dispatcher import Dispatcher

import smigc

SAFE_FLAGS = {"nsz"}


def _dispatchers():
    for info in pkgutil.walk_packages(smigc.__path__, "smigc."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if isinstance(obj, Dispatcher) and getattr(obj.py_func, "__module__", None) == module.__name__:
                yield f"{module.__name__}.{name}", obj


def _flags(option) -> set[str]:
    if option is True:
        return {"fast"}
    if not option:
        return set()
    return set(option)


def test_the_walk_finds_the_kernels():
    names = dict(_dispatchers())
    assert len(names) > 100
    for expected in ("smigc.engine.loop.run_steps", "smigc.f16.kernels.stage_trig", "smigc.air.kernels.air_block"):
        assert expected in names


def test_no_kernel_uses_a_value_changing_fastmath_flag():
    bad = {
        name: sorted(_flags(fn.targetoptions.get("fastmath")) - SAFE_FLAGS)
        for name, fn in _dispatchers()
        if _flags(fn.targetoptions.get("fastmath")) - SAFE_FLAGS
    }
    assert bad == {}, f"fast-math flags that make results depend on inlining or the cache: {bad}"
