"""The compiled engagement loop: the only code that advances time.

The loop wires blocks in a fixed order at each step: sensors -> observation -> law ->
range keeper -> actuators -> plant + target -> RK4. A law is a first-class compiled
function (:data:`smigc.laws.interface.LAW_FUNCTION`), so this one compiled loop flies
every law, and a new law compiles only its own step.

Arrays (model units; :mod:`smigc.sim` packs them), each declared by name and unit in
:mod:`smigc.engine.layout` from the blocks' own layouts (:mod:`smigc.layouts`):

* ``S`` (:data:`STATE`): the chaser's 13 model states, surface positions, the target;
* ``C`` (:data:`LOOP_STATE`): the loop's own state (throttle, commands held between samples);
* ``P`` (:data:`PARAMS`): step, stop limits, the target's, range keeper's, metrics' and
  sensors' blocks, model error;
* ``LP``, ``LS``: the law's parameters and state (the law's own layout);
* ``AP``, ``AS``: the air block's (:mod:`smigc.air.layout`);
* ``M`` (:data:`METRICS`): online metrics; ``hist`` (rows, :data:`HISTORY`): one row per step.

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
