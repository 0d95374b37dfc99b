"""smigc: sliding-mode integrated guidance and control of a chasing UAV (F-16).

Public API: :func:`load_scenario`, :func:`simulate`, the law interface (:class:`Law`,
:class:`LawParams`, :class:`OBS`, :func:`known_laws`, :func:`make_law`), the built-in laws
:class:`SMIGC` and :class:`PPGDI`, the :class:`RangeKeeper`, and :class:`Result` / :class:`Status`.
"""

__version__ = "0.7.2"


def _kernel_cache_dir():
    """numba's cache folder for this exact source tree (unless NUMBA_CACHE_DIR says otherwise).

    numba invalidates a cached function only when its own file changes, but a compiled loop
    inlines kernels and constants from other files (the observation's indices, the plant), so a
    cache next to the sources could outlive a change elsewhere. Keying the folder by a hash of
    every source file makes any change start from a clean cache.
    """
    import hashlib
    import os
    from pathlib import Path

    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    digest = hashlib.sha1(__version__.encode())
    for path in sorted(Path(__file__).parent.rglob("*.py")):
        digest.update(path.as_posix().encode())
        digest.update(path.read_bytes())
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(home, "smigc", "numba", digest.hexdigest()[:16])


def _use_kernel_cache() -> None:
    import numba

    folder = _kernel_cache_dir()
    if folder is not None:
        numba.config.CACHE_DIR = folder


_use_kernel_cache()

from smigc.laws import OBS, Law, LawParams, known_laws, make_law  # noqa: E402
from smigc.laws.ppg_di import PPGDI  # noqa: E402
from smigc.laws.range_keeper import RangeKeeper  # noqa: E402
from smigc.laws.smigc import SMIGC  # noqa: E402
from smigc.result import Result, Status  # noqa: E402
from smigc.scenario import Scenario, load_scenario  # noqa: E402
from smigc.sim import simulate  # noqa: E402

_STUDIES = ("batch", "dispersions", "montecarlo", "envelope")


def __getattr__(name: str):
    """``from smigc import batch`` (and montecarlo, dispersions, envelope) as in 0.5: the modules
    now live in :mod:`smigc.studies`."""
    if name in _STUDIES:
        import importlib

        return importlib.import_module(f"smigc.studies.{name}")
    raise AttributeError(f"module 'smigc' has no attribute {name!r}")


__all__ = [
    "OBS",
    "PPGDI",
    "SMIGC",
    "Law",
    "LawParams",
    "RangeKeeper",
    "Result",
    "Scenario",
    "Status",
    "__version__",
    "known_laws",
    "load_scenario",
    "make_law",
    "simulate",
]
