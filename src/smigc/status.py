"""Status codes shared by the compiled loop, the laws and the results.

A run's status is one of these integers while it is in compiled code; :class:`smigc.result.Status`
gives them names. A law's step returns :data:`OK` or the code of the reason it cannot go on:
one of :data:`LAW_RETURNABLE`, or a code of its own from :data:`LAW_CUSTOM` up, named in the
law's ``stop_reasons``. Any other code, or an exception raised in the step, stops the run as
:data:`LAW_ERROR`.
"""

RUNNING = -1
COMPLETED = 0
ALPHA = 1
BETA = 2
SPEED = 3
GROUND = 4
SINGULAR = 5
NON_FINITE = 6
PITCH = 7
COLLISION = 8
TARGET_ABEAM = 9
LAW_ERROR = 10
"""The law's step raised an exception, or returned a code a law may not return."""

OK = 0
"""What a law's step returns when it produced a command."""

LAW_CUSTOM = 100
"""First code a law may define for itself (``Law.stop_reasons``)."""

LAW_RETURNABLE = (SINGULAR, NON_FINITE, TARGET_ABEAM)
"""The engine's stop codes a law's step may return (besides :data:`OK` and its own codes)."""
