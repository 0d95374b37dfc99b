"""The compiled engagement loop: the only code that advances time.

The loop wires blocks in a fixed order at each step: sensors -> observation -> law ->
range keeper -> actuators -> plant + target -> RK4. A law is a first-class compiled
function (:data:`smigc.laws.interface.LAW_FUNCTION`), so this one compiled loop flies
every law, and a new law compiles only its own step.

Arrays (model units; :mod:`smigc.sim` packs them):

* ``S`` (``S_SIZE``): the chaser's 13 model states, surface positions (elevator, aileron,
  rudder, deg), the target (north ft, east ft, altitude ft, heading rad);
* ``C`` (``C_SIZE``): the loop's own state (the last throttle command);
* ``P`` (``P_SIZE``, indices ``P_*``): step, stop limits, target, range keeper
  (``P_RD``..), model error (``P_AERO_SCALE``..) and sensors (``P_SENSORS``..);
* ``LP``, ``LS``: the law's parameters and state (the law's own layout);
* ``M`` (``M_SIZE``): online metrics; ``hist`` (rows, ``H_SIZE``): one row per step.

Fixed-step RK4, integer step counting (t = k dt), the law sampled at the step start and
its command held (zero-order hold) over the step.
"""

from smigc.engine.accumulate import init_metrics  # noqa: F401
from smigc.engine.compile import (  # noqa: F401
    air_kernel,
    compile_with_progress,
    ensure_compiled,
    is_compiled,
    is_loaded,
    kernel,
    load_once,
    rows_kernel,
)
from smigc.engine.layout import *  # noqa: F401, F403
from smigc.engine.loop import AIR_SIGNATURE, ROWS_SIGNATURE, RUN_SIGNATURE, run_rows, run_steps, still_air  # noqa: F401
from smigc.engine.rk4 import plant_xdot, rk4_step  # noqa: F401
