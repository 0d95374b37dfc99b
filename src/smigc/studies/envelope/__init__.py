"""Capture-region study: fly a law (or several) over a grid of one or two scenario parameters.

:mod:`~smigc.studies.envelope.grid` (axes, cells), :mod:`~smigc.studies.envelope.run` (flying and
writing a grid), :mod:`~smigc.studies.envelope.summary` (capture, reasons, the summary) and
:mod:`~smigc.cli.envelope` (``smigc envelope``). docs/envelope.md is the method note.
"""

from smigc.studies.envelope.grid import (  # noqa: F401
    BEARING_PATH,
    BIG_GRID_CELLS,
    DEFAULT_BEARING,
    DEFAULT_CHUNK_CELLS,
    DEFAULT_ELEVATION,
    DEFAULT_LAWS,
    DEFAULT_SETUP,
    ELEVATION_PATH,
    MAX_AXES,
    MAX_CELLS,
    PARQUET_FILE,
    SUMMARY_FILE,
    Axis,
    Grid,
    apply_overrides,
    axes_from,
    build_grid,
    canonical_path,
    check_axes,
    check_path,
    default_base,
    describe_default_setup,
    law_name,
    load_base,
    parse_axis,
    parse_values,
    range_values,
)
from smigc.studies.envelope.run import (  # noqa: F401
    EnvelopeResult,
    chunked,
    fly_cells,
    fly_grid,
    run_envelope,
    run_grid_chunk,
    write_envelope,
)
from smigc.studies.envelope.summary import (  # noqa: F401
    CAPTURE_CRITERION,
    CAPTURE_LOS_DEG,
    CAPTURE_METRIC,
    REASONS,
    reason_of,
    summarize,
    summarize_law,
)
