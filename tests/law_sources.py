"""The source of a small law file the CLI tests write and load (level flight, or a steady pull)."""

from __future__ import annotations

_TEMPLATE = """
{imports}from numba import njit
from smigc.laws import Law, LawParams, OK
{banner}
@njit(cache=True)
def {step}(obs, params, state, tables, cmd_deg, diag):
    cmd_deg[0] = 0.0
    cmd_deg[1] = {elevator_deg}
    cmd_deg[2] = 0.0
    return OK

class {cls}(Law):
    name = "{name}"
    Params = LawParams
    step = {step}
"""


def level_law(
    name: str = "level",
    *,
    cls: str = "Level",
    banner: str | None = None,
    elevator_deg: float = -2.0,
    step: str = "level_step",
) -> str:
    """A law file holding one parameterless law ``cls`` named ``name`` that holds the elevator at
    ``elevator_deg`` (-2 deg: about level flight on the paper scenario). With ``banner`` the file
    prints it to stderr when it runs, so a test can tell whether reading a scenario ran it."""
    return _TEMPLATE.format(
        imports="import sys\n" if banner else "",
        banner=f'\nprint("{banner}", file=sys.stderr)\n' if banner else "",
        step=step,
        elevator_deg=elevator_deg,
        cls=cls,
        name=name,
    )
