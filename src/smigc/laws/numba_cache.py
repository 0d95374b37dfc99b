"""numba's on-disk cache keyed also by the name of the module a function was compiled in.

numba keys a cached function by its source file, qualified name and bytecode, but the entry
it stores names the function's module, and loading the entry imports that module again
(``numba.core.environment._rebuild_env``). A law file loaded as ``path/file.py:Class`` is the
module ``smigc_user_law_<stem>_<hash>``; the same file imported as ``import file`` is ``file``.
Both found one entry, and whichever came second failed with "No module named ...". Adding
the module's name to the key gives each way of loading its own entry.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator

from numba.core import dispatcher as _dispatcher
from numba.core.caching import FunctionCache

_SWAPPING = threading.RLock()


class ModuleKeyedCache(FunctionCache):
    """numba's function cache, with the function's ``__module__`` in every entry's key."""

    def _index_key(self, sig, codegen):
        return (*super()._index_key(sig, codegen), "module", self._py_func.__module__)


def enable_module_keyed_cache(fn: _dispatcher.Dispatcher) -> None:
    """Cache ``fn`` (a dispatcher) on disk under a key that holds its module's name."""
    fn._cache = ModuleKeyedCache(fn.py_func)


@contextlib.contextmanager
def module_keyed_caching(module_name: str) -> Iterator[None]:
    """While the block runs, ``@njit(cache=True)`` on a function of ``module_name`` keys by that name.

    Wrapped around running a law file, so that its helpers and any step compiled at import
    (``@njit(signature, cache=True)``) get their own entries too; other modules' functions
    keep numba's plain cache.
    """
    with _SWAPPING:  # two threads loading law files at once must restore numba's own cache in order
        plain = _dispatcher.FunctionCache

        def cache_for(py_func):
            if getattr(py_func, "__module__", None) == module_name:
                return ModuleKeyedCache(py_func)
            return plain(py_func)

        _dispatcher.FunctionCache = cache_for
        try:
            yield
        finally:
            _dispatcher.FunctionCache = plain
