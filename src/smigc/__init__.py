"""smigc: sliding-mode integrated guidance and control of a chasing UAV (F-16).

Public API: :func:`load_scenario`, :func:`simulate`, the laws :class:`SMIGC` and
:class:`PPGDI`, the :class:`RangeKeeper`, and :class:`Result` / :class:`Status`.
"""

__version__ = "0.1.0"

from smigc.control.ppg_di import PPGDI  # noqa: E402
from smigc.control.range_keeper import RangeKeeper  # noqa: E402
from smigc.control.smigc import SMIGC  # noqa: E402
from smigc.result import Result, Status  # noqa: E402
from smigc.scenario import Scenario, load_scenario  # noqa: E402
from smigc.sim import simulate  # noqa: E402

__all__ = ["PPGDI", "SMIGC", "RangeKeeper", "Result", "Scenario", "Status", "load_scenario", "simulate", "__version__"]
