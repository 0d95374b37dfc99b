"""Linearisation of the F-16 model: A = df/dx, B = df/du by central differences."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smigc.f16.model import CONTROL_NAMES, STATE_NAMES, stevens_lewis_xdot

_STATE_STEP = np.array([0.1, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1.0, 1.0, 1.0, 1e-3])
_CONTROL_STEP = np.array([1e-4, 1e-3, 1e-3, 1e-3])


@dataclass(frozen=True)
class Linearization:
    """Jacobians of the 13-state model about (x0, u0), in the model's units."""

    A: np.ndarray
    B: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    state_names: tuple[str, ...] = STATE_NAMES
    input_names: tuple[str, ...] = CONTROL_NAMES

    def subsystem(self, states, inputs=()) -> Linearization:
        """The rows/columns of the named states and inputs, e.g. ``("VT", "alpha", "theta", "q")``."""
        si = [self._index(self.state_names, s, "state") for s in states]
        ui = [self._index(self.input_names, s, "input") for s in inputs]
        return Linearization(
            self.A[np.ix_(si, si)],
            self.B[np.ix_(si, ui)],
            self.x0[si],
            self.u0[ui],
            tuple(states),
            tuple(inputs),
        )

    @staticmethod
    def _index(names, name, kind):
        if name not in names:
            raise ValueError(f"unknown {kind} {name!r}: expected one of {', '.join(names)}")
        return names.index(name)

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A, sorted by real part."""
        ev = np.linalg.eigvals(self.A)
        return ev[np.argsort(ev.real)]

    def to_statespace(self):
        """A python-control ``StateSpace`` with full-state output (needs the ``control`` package)."""
        try:
            import control
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_statespace needs python-control: pip install 'smigc[control]'") from exc
        n = self.A.shape[0]
        return control.ss(
            self.A,
            self.B,
            np.eye(n),
            np.zeros((n, self.B.shape[1])),
            states=list(self.state_names),
            inputs=list(self.input_names),
            outputs=list(self.state_names),
        )


def linearize(x0, u0, *, xcg: float = 0.35, tables: str = "textbook") -> Linearization:
    """Central-difference Jacobians of :func:`smigc.f16.stevens_lewis_xdot` about (x0, u0).

    Parameters
    ----------
    x0, u0
        Operating point, (13,) and (4,), in the textbook's units (e.g. ``TrimResult.state``).
    """
    x0 = np.asarray(x0, dtype=float)
    u0 = np.asarray(u0, dtype=float)
    stevens_lewis_xdot(x0, u0, xcg=xcg, tables=tables)  # validates shapes and values
    xs = np.repeat(x0[None, :], 2 * 13, axis=0)
    for i in range(13):
        xs[2 * i, i] += _STATE_STEP[i]
        xs[2 * i + 1, i] -= _STATE_STEP[i]
    fx = stevens_lewis_xdot(xs, u0, xcg=xcg, tables=tables)
    A = ((fx[0::2] - fx[1::2]) / (2.0 * _STATE_STEP[:, None])).T
    us = np.repeat(u0[None, :], 2 * 4, axis=0)
    for j in range(4):
        us[2 * j, j] += _CONTROL_STEP[j]
        us[2 * j + 1, j] -= _CONTROL_STEP[j]
    fu = stevens_lewis_xdot(np.repeat(x0[None, :], 8, axis=0), us, xcg=xcg, tables=tables)
    B = ((fu[0::2] - fu[1::2]) / (2.0 * _CONTROL_STEP[:, None])).T
    return Linearization(A, B, x0, u0)
