"""The in-process chunk pool (the default local runner): same results on any number of
threads and any chunking, every chunk flown once, the final wave on all threads, errors
and the runner choice (default and ``--workers 0`` in-process, ``--workers W`` Dask)."""

from __future__ import annotations

import threading

import pandas as pd
import pytest

from smigc.studies import montecarlo as mc

SPEC = """
[simulation]
duration_s = 4.0

[dispersions]
"geometry.range_m" = { uniform = [2500.0, 3800.0] }
"chaser.heading_deg" = { uniform = [-10.0, 10.0] }
"chaser.speed_mps" = { choice = [154.0, 150.0, 40.0] }
"target.maneuver.kind" = { choice = ["straight", "turn", "weave"] }
"model.aero_scale" = { normal = [1.0, 0.03] }
"""
N = 13


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "threads.toml"
    path.write_text(SPEC)
    base, dispersions, _ = mc.read_campaign_spec(path)
    return base, dispersions


def campaign(spec, chunk: int, n: int = N) -> mc.Campaign:
    base, dispersions = spec
    return mc.Campaign(base, dispersions, n, 3, ("smigc",), chunk)


def results(out) -> pd.DataFrame:
    return pd.read_parquet(out / mc.RESULTS_FILE)


@pytest.fixture(scope="module")
def serial(spec, tmp_path_factory):
    """One thread, one chunk per engagement: nothing runs concurrently."""
    out = tmp_path_factory.mktemp("serial") / "mc"
    mc.execute(campaign(spec, 1), out, workers=0, threads=1)
    return results(out)


@pytest.mark.parametrize(("threads", "chunk"), [(2, 4), (3, 2), (2, 13), (4, 5)])
def test_same_results_on_any_number_of_threads_and_chunking(spec, serial, tmp_path, threads, chunk):
    out = tmp_path / "mc"
    mc.execute(campaign(spec, chunk), out, workers=0, threads=threads)
    frame = results(out)
    assert set(frame["status"]) >= {"completed", "untrimmable"}
    pd.testing.assert_frame_equal(frame, serial)


def _recording_chunk_fn(heard: list, lock: threading.Lock):
    def chunk_fn(spec_json, c, out, threads=None):
        with lock:
            heard.append((c, threads, threading.current_thread().name))
        return mc.run_chunk(spec_json, c, out, threads)

    return chunk_fn


def test_every_chunk_once_and_the_final_wave_on_all_threads(spec, tmp_path, monkeypatch):
    heard, lock = [], threading.Lock()
    camp = campaign(spec, 2)  # 7 chunks
    monkeypatch.setattr(mc, "in_process_threads", lambda: 2)
    mc.execute(camp, tmp_path / "mc", chunk_fn=_recording_chunk_fn(heard, lock))
    assert sorted(c for c, _, _ in heard) == list(range(camp.n_chunks))
    threads = sorted(t for _, t, _ in heard)
    assert threads == [1] * (camp.n_chunks - 2) + [2, 2], heard
    assert all(name.startswith("smigc-chunk") for _, _, name in heard)


def test_one_thread_flies_the_chunks_in_order_on_this_thread(spec, tmp_path):
    heard, lock = [], threading.Lock()
    mc.execute(campaign(spec, 3), tmp_path / "mc", workers=0, threads=1, chunk_fn=_recording_chunk_fn(heard, lock))
    assert heard == [(c, 1, threading.current_thread().name) for c in range(5)]


def test_a_failing_chunk_stops_the_campaign_and_flies_no_more(spec, tmp_path):
    flown, lock = [], threading.Lock()

    def chunk_fn(spec_json, c, out, threads=None):
        if c == 1:
            raise RuntimeError("boom in chunk 1")
        with lock:
            flown.append(c)
        return mc.run_chunk(spec_json, c, out, threads)

    camp = campaign(spec, 1, n=40)
    with pytest.raises(RuntimeError, match="boom in chunk 1"):
        mc.execute(camp, tmp_path / "mc", threads=2, chunk_fn=chunk_fn)
    assert len(flown) < camp.n_chunks - 1
    on_disk = sorted(p.name for p in (tmp_path / "mc" / mc.CHUNK_DIR).glob("chunk-*.parquet"))
    assert on_disk == [f"chunk-{c:06d}.parquet" for c in sorted(flown)]
    assert not (tmp_path / "mc" / mc.RESULTS_FILE).exists()


@pytest.mark.parametrize(("workers", "dask"), [(None, False), (0, False), (1, True), (2, True)])
def test_default_and_zero_workers_fly_in_process_others_on_dask(spec, tmp_path, monkeypatch, workers, dask):
    used = []

    def fake_dask(spec_json, todo, out, workers, scheduler, bar, laws, chunk_fn=None):
        used.append(workers)
        for c in todo:
            mc.run_chunk(spec_json, c, str(out), 1)

    monkeypatch.setattr(mc, "_run_dask", fake_dask)
    mc.execute(campaign(spec, 5), tmp_path / "mc", workers=workers)
    assert used == ([workers] if dask else [])


def test_threads_must_be_positive(spec, tmp_path):
    with pytest.raises(ValueError, match="threads"):
        mc.execute(campaign(spec, 5), tmp_path / "mc", threads=0)


def test_a_fresh_process_flies_on_threads_without_loading_the_kernels_first(spec, tmp_path):
    """execute() straight from the API: the chunk threads must not race to load the loop."""
    import subprocess
    import sys

    out = tmp_path / "mc"
    code = (
        "import sys\nfrom pathlib import Path\n"
        "from smigc.studies import montecarlo as mc\n"
        f"base, d, _ = mc.read_campaign_spec({str(tmp_path / 'spec.toml')!r})\n"
        "mc.execute(mc.Campaign(base, d, 6, 3, ('smigc',), 1), Path(sys.argv[1]), threads=2)\n"
    )
    (tmp_path / "spec.toml").write_text(SPEC)
    proc = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert len(results(out)) == 6
