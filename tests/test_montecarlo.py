"""Monte Carlo campaigns: members equal single runs, results independent of chunking and
workers (in-process, local Dask, a Dask scheduler started here), resume after a kill.

Every comparison is against something computed independently of the campaign machinery:
single runs of scenarios rebuilt here from the sampled columns, or the same campaign run
another way.
"""

from __future__ import annotations

import math
import shutil
import signal
import socket
import subprocess
import sys
import time
import tomllib
from importlib import resources
from pathlib import Path

import pandas as pd
import pytest

import smigc
from smigc import cli
from smigc.engine.metrics import METRIC_NAMES
from smigc.scenario import scenario_from_dict
from smigc.studies import montecarlo as mc

PAPER_TOML = resources.files("smigc").joinpath("scenarios/paper.toml").read_text()
assert "duration_s = 130.0" in PAPER_TOML and "[dispersions]" not in PAPER_TOML and "[sensors]" not in PAPER_TOML

DISPERSIONS = """
[sensors]
attitude_deg = 0.05
rates_dps = 0.05

[dispersions]
"geometry.range_m" = { uniform = [2500.0, 3800.0] }
"geometry.los_bearing_deg" = { uniform = [35.0, 50.0] }
"geometry.los_elevation_deg" = { uniform = [12.0, 22.0] }
"chaser.heading_deg" = { uniform = [-10.0, 10.0] }
"chaser.speed_mps" = { choice = [154.0, 150.0, 40.0] }
"target.speed_mps" = { normal = [154.0, 5.0] }
"target.maneuver.kind" = { choice = ["straight", "turn", "weave"] }
"target.maneuver.turn_rate_dps" = { uniform = [-3.0, 3.0] }
"model.aero_scale" = { normal = [1.0, 0.03] }
"controller.smigc.omega_n_rps" = { uniform = [0.8, 2.4] }
"""
N, SEED, CHUNK = 30, 11, 7


def campaign_toml(duration_s: float = 30.0, dispersions: str = DISPERSIONS) -> str:
    return PAPER_TOML.replace("duration_s = 130.0", f"duration_s = {duration_s}") + dispersions


def run_cli(*args) -> int:
    return cli.main(["montecarlo", *map(str, args)])


def read(out: Path) -> pd.DataFrame:
    return pd.read_parquet(out / "results.parquet")


def _set(data: dict, path: str, value) -> None:
    node = data
    parts = path.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


def rebuild(toml_text: str, row, paths) -> dict:
    """The scenario of one parquet row, rebuilt here from the base TOML and its columns."""
    data = tomllib.loads(toml_text)
    data.pop("dispersions", None)
    for path in paths:
        value = row[path]
        _set(data, path, value.item() if hasattr(value, "item") else value)
    data["sensors"]["seed"] = int(row["seed"])
    return data


def same(a, b) -> bool:
    a, b = float(a), float(b)
    return (math.isnan(a) and math.isnan(b)) or a == b


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "dispersed30.toml"
    path.write_text(campaign_toml())
    return path


@pytest.fixture(scope="module")
def paths(spec):
    return sorted(tomllib.loads(spec.read_text())["dispersions"])


@pytest.fixture(scope="module")
def reference(spec, tmp_path_factory):
    """The campaign flown in-process with chunks of 7."""
    out = tmp_path_factory.mktemp("ref") / "camp"
    assert run_cli(spec, "--n", N, "--seed", SEED, "--workers", 0, "--chunk-size", CHUNK, "--out", out) == 0
    return out


def test_reference_campaign_has_every_kind_of_outcome(reference):
    df = read(reference)
    assert len(df) == N
    statuses = set(df["status"])
    assert "completed" in statuses and "untrimmable" in statuses
    assert statuses - {"completed", "untrimmable"}, "expected at least one departure"
    assert sorted(p.name for p in (reference / "chunks").glob("*.parquet")) == [
        f"chunk-{c:06d}.parquet" for c in range(math.ceil(N / CHUNK))
    ]


def test_members_equal_single_runs_of_the_rebuilt_scenarios(reference, spec, paths):
    """Each row = the scenario rebuilt from its sampled columns and seed, flown alone."""
    df = read(reference)
    text = spec.read_text()
    for _, row in df.iterrows():
        scenario = scenario_from_dict(rebuild(text, row, paths), name="dispersed30")
        if row["chaser.speed_mps"] == 40.0:
            assert row["status"] == "untrimmable"
            with pytest.raises(ValueError, match="trim"):
                smigc.simulate(scenario)
            assert all(math.isnan(row[m]) for m in METRIC_NAMES if m != "stop_time_s")
            continue
        single = smigc.simulate(scenario)
        assert row["status"] == single.status.label, row["engagement"]
        bad = {m: (row[m], single.metrics[m]) for m in METRIC_NAMES if not same(row[m], single.metrics[m])}
        assert not bad, (row["engagement"], bad)


def test_same_results_with_other_chunk_sizes(reference, spec, tmp_path):
    for chunk in (20, 1):
        out = tmp_path / f"chunk{chunk}"
        n = N if chunk == 20 else 9
        assert run_cli(spec, "--n", n, "--seed", SEED, "--workers", 0, "--chunk-size", chunk, "--out", out) == 0
        want = read(reference)
        if n < N:  # a smaller campaign is the first rows of the larger one
            want = want[want["engagement"] < n].reset_index(drop=True)
        pd.testing.assert_frame_equal(read(out), want)
        assert len(list((out / "chunks").glob("*.parquet"))) == math.ceil(n / chunk)


def test_another_seed_gives_other_samples(reference, spec, tmp_path, paths):
    out = tmp_path / "seed12"
    assert run_cli(spec, "--n", 5, "--seed", SEED + 1, "--workers", 0, "--out", out) == 0
    a, b = read(reference).head(5), read(out)
    assert (a["seed"].to_numpy() != b["seed"].to_numpy()).all()
    assert (a["geometry.range_m"].to_numpy() != b["geometry.range_m"].to_numpy()).all()


def test_same_results_on_a_local_dask_cluster(reference, spec, tmp_path, monkeypatch):
    """2 Dask workers give the in-process results; a window of 2 chunks in flight (refilled as
    they finish) still flies every chunk once."""
    monkeypatch.setattr(mc, "WINDOW_MIN", 2)
    monkeypatch.setattr(mc, "WINDOW_PER_THREAD", 1)
    out = tmp_path / "dask2"
    assert run_cli(spec, "--n", N, "--seed", SEED, "--workers", 2, "--chunk-size", 2, "--out", out) == 0
    assert len(list((out / "chunks").glob("chunk-*.parquet"))) == math.ceil(N / 2) > 2
    pd.testing.assert_frame_equal(read(out), read(reference))


# --- resume ----------------------------------------------------------------------------------


def _interrupted_copy(reference: Path, dst: Path, drop: set[int]) -> dict[str, int]:
    """A copy of a finished campaign as a kill would leave it: some chunks missing, no
    results; returns the modification times of the chunks left."""
    shutil.copytree(reference, dst)
    for name in ("results.parquet", "summary.json", *(p.name for p in dst.glob("*.png"))):
        (dst / name).unlink()
    for c in drop:
        (dst / "chunks" / f"chunk-{c:06d}.parquet").unlink()
    return {p.name: p.stat().st_mtime_ns for p in (dst / "chunks").glob("*.parquet")}


def test_resume_recomputes_only_the_missing_chunks(reference, spec, tmp_path, monkeypatch):
    out = tmp_path / "resumed"
    kept = _interrupted_copy(reference, out, {1, 3})
    (out / "chunks" / "chunk-000001.tmp").write_bytes(b"half-written")  # a write cut short
    calls = []
    real = mc.run_chunk

    def counting(spec_json, c, out_dir, threads=None):
        calls.append(c)
        return real(spec_json, c, out_dir, threads)

    monkeypatch.setattr(mc, "run_chunk", counting)
    time.sleep(0.01)
    args = (spec, "--n", N, "--seed", SEED, "--workers", 0, "--chunk-size", CHUNK, "--out", out)
    assert run_cli(*args, "--resume") == 0
    assert sorted(calls) == [1, 3]
    after = {p.name: p.stat().st_mtime_ns for p in (out / "chunks").glob("*.parquet")}
    assert {k: after[k] for k in kept} == kept  # finished chunks untouched
    assert set(after) == set(kept) | {"chunk-000001.parquet", "chunk-000003.parquet"}
    assert not list((out / "chunks").glob("*.tmp"))
    pd.testing.assert_frame_equal(read(out), read(reference))
    assert (out / "summary.json").read_text().count('"by_controller"') == 1
    # resuming a finished campaign redoes nothing and changes nothing
    calls.clear()
    assert run_cli(*args, "--resume") == 0
    assert calls == []
    pd.testing.assert_frame_equal(read(out), read(reference))


def test_reusing_a_folder_without_resume_is_refused(reference, spec, tmp_path, capsys):
    out = tmp_path / "reuse"
    shutil.copytree(reference, out)
    before = read(out)
    capsys.readouterr()
    assert run_cli(spec, "--n", N, "--seed", SEED, "--workers", 0, "--chunk-size", CHUNK, "--out", out) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("smigc: error:") and "\n" not in err
    assert "--resume" in err and str(out) in err
    pd.testing.assert_frame_equal(read(out), before)


@pytest.mark.parametrize(
    "change, fragment",
    [
        (("--seed", SEED + 1), "different campaign"),
        (("--n", N + 1), "different campaign"),
        (("--controller", "ppg-di"), "different campaign"),
        (("--chunk-size", CHUNK + 1), "chunk size"),
    ],
)
def test_resume_of_another_campaign_is_refused(reference, spec, tmp_path, capsys, change, fragment):
    out = tmp_path / "other"
    _interrupted_copy(reference, out, {2})
    opts = {"--n": N, "--seed": SEED, "--chunk-size": CHUNK}
    extra = []
    if change[0] in opts:
        opts[change[0]] = change[1]
    else:
        extra = list(change)
    args = [spec, "--workers", 0, "--out", out, "--resume", *extra]
    for k, v in opts.items():
        args += [k, v]
    capsys.readouterr()
    assert run_cli(*args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("smigc: error: --resume") and fragment in err and "\n" not in err
    assert not (out / "chunks" / "chunk-000002.parquet").exists()  # nothing was flown


def test_resume_of_an_empty_folder_is_refused(spec, tmp_path, capsys):
    out = tmp_path / "empty"
    out.mkdir()
    assert run_cli(spec, "--n", 3, "--workers", 0, "--out", out, "--resume") == 2
    err = capsys.readouterr().err.strip()
    assert "--resume" in err and "campaign.json" in err and "\n" not in err


KILL_N, KILL_CHUNK = 200, 5
KILL_DISPERSIONS = """
[dispersions]
"geometry.range_m" = { uniform = [2500.0, 3800.0] }
"chaser.heading_deg" = { uniform = [-10.0, 10.0] }
"target.maneuver.kind" = { choice = ["straight", "turn", "weave"] }
"model.aero_scale" = { normal = [1.0, 0.03] }
"""


def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path):
    spec = tmp_path / "kill.toml"
    spec.write_text(campaign_toml(duration_s=20.0, dispersions=KILL_DISPERSIONS))
    out = tmp_path / "killed"
    args = [spec, "--n", KILL_N, "--seed", 5, "--workers", 0, "--chunk-size", KILL_CHUNK, "--out", out]
    proc = subprocess.Popen(
        [sys.executable, "-m", "smigc", "montecarlo", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    chunks = out / "chunks"
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if chunks.is_dir() and any(chunks.glob("chunk-*.parquet")):
                break
            time.sleep(0.005)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    n_chunks = math.ceil(KILL_N / KILL_CHUNK)
    done = {p.name: p.stat().st_mtime_ns for p in chunks.glob("chunk-*.parquet")}
    assert 1 <= len(done) < n_chunks, f"{len(done)} of {n_chunks} chunks: the run was not interrupted mid-way"
    assert proc.returncode == 130, err
    assert "--resume" in err
    assert not (out / "results.parquet").exists()

    time.sleep(0.01)
    assert cli.main(["montecarlo", *map(str, args), "--resume"]) == 0
    after = {p.name: p.stat().st_mtime_ns for p in chunks.glob("chunk-*.parquet")}
    assert len(after) == n_chunks
    assert {k: after[k] for k in done} == done

    ref = tmp_path / "uninterrupted"
    ref_args = [spec, "--n", KILL_N, "--seed", 5, "--workers", 0, "--chunk-size", 50, "--out", ref]
    assert cli.main(["montecarlo", *map(str, ref_args)]) == 0
    pd.testing.assert_frame_equal(read(out), read(ref))


# --- a Dask scheduler and two workers started here -------------------------------------------


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask_cmd(kind: str) -> list[str]:
    exe = shutil.which("dask")
    if exe:
        return [exe, kind]
    module = {"scheduler": "distributed.cli.dask_scheduler", "worker": "distributed.cli.dask_worker"}[kind]
    return [sys.executable, "-m", module]


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    pytest.importorskip("distributed")
    from distributed import Client

    work = tmp_path_factory.mktemp("dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = []
    logs = []

    def start(cmd, name):
        log = open(work / f"{name}.log", "w")
        logs.append(log)
        procs.append(subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=work))

    try:
        start([*_dask_cmd("scheduler"), "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], "scheduler")
        for i in range(2):
            start(
                [
                    *_dask_cmd("worker"),
                    address,
                    "--nthreads",
                    "1",
                    "--nworkers",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--local-directory",
                    str(work / f"w{i}"),
                    "--memory-limit",
                    "0",
                ],
                f"worker{i}",
            )
        try:
            client = Client(address, timeout="30s")
            client.wait_for_workers(2, timeout=30)
            client.close()
        except Exception as exc:  # noqa: BLE001 - any failure to start means: skip
            logs_text = "".join((work / f"{n}.log").read_text()[-500:] for n in ("scheduler", "worker0", "worker1"))
            pytest.skip(f"could not start a Dask scheduler and two workers: {exc!r}\n{logs_text}")
        yield address
    finally:
        # workers first (a worker whose scheduler is gone waits to reconnect), then the scheduler
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for log in logs:
            log.close()


def test_same_results_through_a_dask_scheduler(reference, spec, tmp_path, scheduler):
    out = tmp_path / "sched"
    assert run_cli(spec, "--n", N, "--seed", SEED, "--scheduler", scheduler, "--chunk-size", 4, "--out", out) == 0
    pd.testing.assert_frame_equal(read(out), read(reference))
    assert len(list((out / "chunks").glob("*.parquet"))) == math.ceil(N / 4)
    assert (out / "summary.json").is_file()


def test_resume_through_a_dask_scheduler(reference, spec, tmp_path, scheduler):
    out = tmp_path / "sched-resume"
    kept = _interrupted_copy(reference, out, {2, 3})
    args = (spec, "--n", N, "--seed", SEED, "--scheduler", scheduler, "--chunk-size", CHUNK, "--out", out)
    assert run_cli(*args, "--resume") == 0
    after = {p.name: p.stat().st_mtime_ns for p in (out / "chunks").glob("*.parquet")}
    assert {k: after[k] for k in kept} == kept
    pd.testing.assert_frame_equal(read(out), read(reference))
