"""No input hangs the machine or exhausts it (issue 23, item 4): physical lower bounds on the
turbulence sample spacing and the law's sample rate, bounded ``--acmi-rate`` and ``--fps``,
and a long single run that Ctrl-C stops within about a second."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import smigc
from smigc import cli, sim
from smigc.scenario import scenario_from_dict


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("smigc: error:") and "\n" not in err and "Traceback" not in err, err
    return err


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "text, field",
    [
        ("[turbulence]\nsample_spacing_m = 1e-6\n", "turbulence.sample_spacing_m"),
        ("[turbulence]\nsample_spacing_m = 0.3\n", "turbulence.sample_spacing_m"),
        ("[turbulence]\nwingspan_m = 0.5\n", "wingspan_m"),
        ("[sensors]\nsample_rate_hz = 0.001\n", "sensors.sample_rate_hz"),
        ("[sensors]\nsample_rate_hz = 0.5\n", "sensors.sample_rate_hz"),
    ],
)
def test_settings_below_their_physical_floor_exit_2_at_once(text, field, tmp_path, capsys):
    start = time.perf_counter()
    assert cli.main(["run", str(write(tmp_path, text)), "--out", str(tmp_path / "o")]) == 2
    err = one_line_error(capsys)
    assert field in err and ("below" in err or "shorter" in err), err
    assert time.perf_counter() - start < 10.0


def test_the_floors_themselves_are_accepted():
    from smigc.air.config import MIN_SAMPLE_SPACING_M, TurbulenceConfig
    from smigc.engine.sensors import MIN_SAMPLE_RATE_HZ

    assert TurbulenceConfig(sample_spacing_m=MIN_SAMPLE_SPACING_M).effective_spacing_m == MIN_SAMPLE_SPACING_M
    assert TurbulenceConfig(wingspan_m=3 * MIN_SAMPLE_SPACING_M).effective_spacing_m == pytest.approx(0.3048)
    s = scenario_from_dict({"sensors": {"sample_rate_hz": MIN_SAMPLE_RATE_HZ}})
    assert s.sample_steps == 100


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["run", "paper", "--acmi", "--acmi-rate", "1e15"], "--acmi-rate"),
        (["run", "paper", "--acmi", "--acmi-rate", "nan"], "--acmi-rate"),
        (["acmi", "DIR", "--acmi-rate", "1e15"], "--acmi-rate"),
        (["animate", "DIR", "--out", "x.gif", "--fps", "1e15"], "--fps"),
        (["animate", "DIR", "--out", "x.gif", "--fps", "inf"], "--fps"),
    ],
)
def test_output_rates_are_bounded_and_named(argv, flag, tmp_path, capsys):
    argv = [str(tmp_path / "missing") if a == "DIR" else a for a in argv]
    try:
        code = cli.main(argv)
    except SystemExit as stop:  # argparse's own exit, for a bad --acmi-rate
        code = stop.code
    assert code == 2
    err = one_line_error(capsys)
    assert flag in err and ("at most" in err), err


def test_write_acmi_and_animation_refuse_rates_beyond_their_bounds():
    from smigc.outputs.animate import MAX_FPS, check_fps

    check_fps(MAX_FPS)
    with pytest.raises(ValueError, match="--fps must be above 0 and at most 60"):
        check_fps(1e15)
    from smigc.outputs.acmi import MAX_RATE_HZ, write_acmi

    with pytest.raises(ValueError, match="at most 1000 Hz"):
        write_acmi(_run_folder_stub(), "x.acmi", rate_hz=2 * MAX_RATE_HZ)


def _run_folder_stub():
    class Run:
        kind = "run"

    return Run()


def test_a_run_flown_in_calls_equals_one_call_bit_for_bit(monkeypatch):
    """Calls of an odd number of steps, in turbulence updated every 2 and 3 steps, with a lower
    law rate: each call begins where the disturbance block runs (call_steps rounds), so the
    history is that of one call."""
    for update_every in (2, 3):
        scenario = scenario_from_dict(
            {
                "simulation": {"duration_s": 2.0},
                "turbulence": {"intensity": "severe", "update_every_steps": update_every, "seed": 3},
                "sensors": {"sample_rate_hz": 20.0},
            }
        )
        monkeypatch.setattr(sim, "STEPS_PER_CALL", 10**9)
        whole = smigc.simulate(scenario)
        monkeypatch.setattr(sim, "STEPS_PER_CALL", 7)
        assert sim.call_steps(scenario.simulation.n_steps, update_every, False) == update_every * (7 // update_every)
        pieces = smigc.simulate(scenario)
        assert pieces.status == whole.status
        for name, values in whole.channels.items():
            np.testing.assert_array_equal(pieces.channels[name], values, err_msg=name)


LONG_RUN = textwrap.dedent(
    """
    import sys
    from smigc import cli, sim
    from smigc.scenario import load_scenario

    scenario = load_scenario(sys.argv[1])
    sim.ensure_compiled(scenario.law(), notify=False)
    print("flying", flush=True)
    raise SystemExit(cli.main(["run", sys.argv[1], "--out", sys.argv[2]]))
    """
)


def test_ctrl_c_stops_a_long_run_within_a_second_with_one_line(tmp_path):
    """A 15,000 s run (1.5 million steps, about 9 s of flight at full speed): SIGINT a second
    into the flight is answered within a second, with one line and exit 130, and no files.
    (The interpreter's own teardown after that line, ~0.3 s on an idle host, is not counted.)"""
    toml = write(tmp_path, "[simulation]\nduration_s = 15000.0\n")
    out = tmp_path / "out"
    src = str(Path(smigc.__file__).parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen(
        [sys.executable, "-c", LONG_RUN, str(toml), str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    lines: list[tuple[float, str]] = []
    reader = threading.Thread(target=lambda: lines.extend((time.perf_counter(), line) for line in proc.stderr))
    try:
        assert proc.stdout.readline().strip() == "flying"
        reader.start()
        time.sleep(1.0)  # loading the scenario and the trim take a few ms: the flight is under way
        assert proc.poll() is None, lines
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
        reader.join(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, lines
    assert [line.strip() for _, line in lines] == ["smigc: interrupted"], lines
    answered = lines[0][0] - sent
    assert answered < 1.0, f"answered {answered:.2f} s after Ctrl-C"
    assert not (out / "history.csv").exists()
