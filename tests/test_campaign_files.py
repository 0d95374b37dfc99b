"""A campaign's files are checked and never half-written (issue 23, item 5), and a campaign
too big for the memory is refused up front (item 4).

One small campaign is flown once (module fixture) and copied into each test's folder, where
it is tampered with, starved of disk or locked; every test ends with either that campaign's
results or a one-line refusal naming the file, never other results with exit 0.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
from importlib import resources
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest

from smigc import cli
from smigc.outputs import atomic
from smigc.studies import campaign_files
from smigc.studies import montecarlo as mc

PAPER_TOML = resources.files("smigc").joinpath("scenarios/paper.toml").read_text()
assert "duration_s = 130.0" in PAPER_TOML
DISPERSIONS = """
[dispersions]
"geometry.range_m" = { uniform = [2500.0, 3800.0] }
"chaser.heading_deg" = { uniform = [-10.0, 10.0] }
"""
N, CHUNK, SEED = 8, 2, 7
N_CHUNKS = 4


def run(*args) -> int:
    return cli.main(["montecarlo", *map(str, args)])


def campaign_args(spec: Path, out: Path, *extra) -> list:
    return [spec, "--n", N, "--seed", SEED, "--workers", 0, "--chunk-size", CHUNK, "--out", out, *extra]


def results(out: Path) -> pd.DataFrame:
    return pd.read_parquet(out / "results.parquet")


def summary(out: Path) -> dict:
    data = json.loads((out / "summary.json").read_text())
    data.pop("wall_time_s")
    return data


def chunk(out: Path, c: int) -> Path:
    return out / "chunks" / f"chunk-{c:06d}.parquet"


def one_line(err: str) -> str:
    lines = [line for line in err.strip().splitlines() if line.startswith("smigc: error:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def temporaries(out: Path) -> list[str]:
    return sorted(p.name for p in out.rglob(".*") if ".tmp" in p.name)


@pytest.fixture(scope="module")
def spec(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("files-spec") / "files.toml"
    path.write_text(PAPER_TOML.replace("duration_s = 130.0", "duration_s = 3.0") + DISPERSIONS)
    return path


@pytest.fixture(scope="module")
def finished(spec, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("files-ref") / "camp"
    assert run(*campaign_args(spec, out)) == 0
    assert len(list((out / "chunks").glob("chunk-*.parquet"))) == N_CHUNKS
    return out


@pytest.fixture
def copy(finished, tmp_path) -> Path:
    out = tmp_path / "camp"
    shutil.copytree(finished, out)
    return out


@pytest.fixture
def flown(monkeypatch) -> list[int]:
    """The chunks flown from here on."""
    calls = []
    real = mc.run_chunk

    def counting(spec_json, c, out_dir, threads=None):
        calls.append(c)
        return real(spec_json, c, out_dir, threads)

    monkeypatch.setattr(mc, "run_chunk", counting)
    return calls


def assert_same_campaign(out: Path, finished: Path) -> None:
    pd.testing.assert_frame_equal(results(out), results(finished))
    assert summary(out) == summary(finished)


# --- each chunk says what it is ------------------------------------------------------------


def test_each_chunk_carries_its_campaign_range_and_seed(finished):
    fingerprint = mc.Campaign.from_json(json.loads((finished / "campaign.json").read_text())).identity()
    for c in range(N_CHUNKS):
        identity = json.loads(pq.read_schema(chunk(finished, c)).metadata[mc.CHUNK_META_KEY])
        assert identity == {
            "campaign": fingerprint,
            "chunk": c,
            "first": CHUNK * c,
            "stop": CHUNK * (c + 1),
            "seed": SEED,
            "controllers": ["smigc"],
            "rows": CHUNK,
        }
        assert pd.read_parquet(chunk(finished, c))["engagement"].tolist() == [CHUNK * c, CHUNK * c + 1]


def test_a_chunk_copied_over_another_is_flown_again_on_resume(copy, finished, spec, flown, capsys):
    shutil.copyfile(chunk(copy, 1), chunk(copy, 2))
    assert run(*campaign_args(spec, copy, "--resume")) == 0
    assert flown == [2]
    err = capsys.readouterr().err
    assert f"{chunk(copy, 2)} holds chunk 1 (engagements 2 to 3), not chunk 2 (engagements 4 to 5)" in err
    assert "nothing to do" not in err
    assert_same_campaign(copy, finished)


def test_a_chunk_of_another_campaign_is_flown_again(copy, finished, spec, tmp_path, flown, capsys):
    other = tmp_path / "other"
    assert run(spec, "--n", N, "--seed", SEED + 1, "--workers", 0, "--chunk-size", CHUNK, "--out", other) == 0
    shutil.copyfile(chunk(other, 3), chunk(copy, 3))  # the same chunk of a campaign with another seed
    flown.clear()
    assert run(*campaign_args(spec, copy, "--resume")) == 0
    assert flown == [3]
    assert "belongs to another campaign" in capsys.readouterr().err
    assert_same_campaign(copy, finished)


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _empty(path: Path) -> None:
    path.write_bytes(b"")


def _zero_the_middle(path: Path) -> None:
    """Zeroes over the middle third: data pages (whose checksums fail), footer intact."""
    data = bytearray(path.read_bytes())
    third = len(data) // 3
    data[third : 2 * third] = bytes(third)
    path.write_bytes(bytes(data))


def _strip_identity(path: Path) -> None:
    """The same rows, written without the identity (as smigc 0.5.2 wrote chunks)."""
    pd.read_parquet(path).to_parquet(path, index=False)


@pytest.mark.parametrize("damage", [_truncate, _empty, _zero_the_middle, _strip_identity])
def test_a_damaged_chunk_is_flown_again_on_resume(copy, finished, spec, flown, capsys, damage):
    damage(chunk(copy, 1))
    assert run(*campaign_args(spec, copy, "--resume")) == 0
    assert flown == [1]
    err = capsys.readouterr().err
    assert f"{chunk(copy, 1)}" in err and "flying chunk 1 again" in err
    assert "written again" not in err
    assert_same_campaign(copy, finished)


def test_a_stray_chunk_is_ignored_with_a_warning(copy, finished, spec, flown, capsys):
    stray = [chunk(copy, N_CHUNKS), copy / "chunks" / "chunk-extra.parquet"]
    for path in stray:
        shutil.copyfile(chunk(copy, 0), path)
    assert run(*campaign_args(spec, copy, "--resume")) == 0
    assert flown == []
    err = capsys.readouterr().err
    for path in stray:
        assert f"warning: ignoring {path}" in err
        assert path.is_file()  # left alone
    assert "Traceback" not in err
    assert_same_campaign(copy, finished)


def test_resume_says_the_outputs_were_written_again_only_once_they_were(copy, spec, monkeypatch, capsys):
    import smigc.outputs.mc_plots

    def full_disk(frame, out):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(smigc.outputs.mc_plots, "write_campaign_figures", full_disk)
    assert run(*campaign_args(spec, copy, "--resume")) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in one_line(err)
    assert "written again" not in err
    monkeypatch.undo()
    assert run(*campaign_args(spec, copy, "--resume")) == 0
    assert "nothing to do" in capsys.readouterr().err


# --- whole or absent -------------------------------------------------------------------------


def test_replacing_keeps_the_old_file_when_the_writer_fails(tmp_path):
    target = tmp_path / "summary.json"
    target.write_text("old")
    for error in (OSError(errno.ENOSPC, "No space left on device"), KeyboardInterrupt()):
        with pytest.raises(type(error), match=f"cannot write {target}" if isinstance(error, OSError) else None):
            with atomic.replacing(target) as tmp:
                assert tmp.parent == tmp_path and tmp.suffix == ".json"
                tmp.write_text("half of the ne")
                raise error
        assert target.read_text() == "old"
        assert list(tmp_path.iterdir()) == [target]
    atomic.write_text(target, "new")
    assert target.read_text() == "new" and list(tmp_path.iterdir()) == [target]


def _full_disk_for(monkeypatch, name_part: str, method=Path.write_text):
    """Path.write_text fails for files whose name holds ``name_part``, having written half."""

    def write_text(self, data, *args, **kwargs):
        if name_part in self.name:
            method(self, data[: len(data) // 2], *args, **kwargs)
            raise OSError(errno.ENOSPC, "No space left on device")
        return method(self, data, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", write_text)


def test_a_full_disk_while_campaign_json_is_written_leaves_no_campaign_json(
    spec, finished, tmp_path, monkeypatch, capsys
):
    out = tmp_path / "camp"
    _full_disk_for(monkeypatch, "campaign.json")
    assert run(*campaign_args(spec, out)) == 2
    line = one_line(capsys.readouterr().err)
    assert f"cannot write {out / 'campaign.json'}: No space left on device" in line
    assert not (out / "campaign.json").exists()
    assert temporaries(out) == []
    monkeypatch.undo()
    assert run(*campaign_args(spec, out)) == 0  # a fresh run is not blocked
    assert_same_campaign(out, finished)


def test_a_full_disk_while_a_chunk_is_written_resumes_to_the_same_campaign(
    spec, finished, tmp_path, monkeypatch, capsys
):
    out = tmp_path / "camp"
    real = pq.write_table

    def write_table(table, where, **kwargs):
        if json.loads(table.schema.metadata[mc.CHUNK_META_KEY])["chunk"] == 2:
            Path(where).write_bytes(b"PAR1 half a chunk")
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(table, where, **kwargs)

    monkeypatch.setattr(pq, "write_table", write_table)
    assert run(*campaign_args(spec, out)) == 2
    assert f"cannot write {chunk(out, 2)}: No space left on device" in one_line(capsys.readouterr().err)
    assert not chunk(out, 2).exists() and temporaries(out) == []
    assert not (out / "results.parquet").exists()
    monkeypatch.undo()
    assert run(*campaign_args(spec, out, "--resume")) == 0
    assert_same_campaign(out, finished)


def test_a_full_disk_while_results_are_rewritten_keeps_the_old_ones(copy, spec, monkeypatch, capsys):
    before = {name: (copy / name).read_bytes() for name in ("results.parquet", "summary.json")}
    real = pd.DataFrame.to_parquet

    def to_parquet(self, path, *args, **kwargs):
        Path(path).write_bytes(b"PAR1 half")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, "to_parquet", to_parquet)
    assert run(*campaign_args(spec, copy, "--resume")) == 2
    assert f"cannot write {copy / 'results.parquet'}" in one_line(capsys.readouterr().err)
    assert {name: (copy / name).read_bytes() for name in before} == before
    assert temporaries(copy) == []
    monkeypatch.setattr(pd.DataFrame, "to_parquet", real)


def test_an_empty_campaign_json_does_not_block_a_fresh_run_or_a_resume(copy, finished, spec, tmp_path, flown, capsys):
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    (fresh / "campaign.json").write_text("")
    assert run(*campaign_args(spec, fresh)) == 0
    assert_same_campaign(fresh, finished)
    (copy / "campaign.json").write_text("")
    flown.clear()
    assert run(*campaign_args(spec, copy, "--resume")) == 0
    assert flown == []  # its chunks identify themselves as this campaign's
    assert "campaign.json is missing or unreadable" in capsys.readouterr().err
    assert json.loads((copy / "campaign.json").read_text()) == json.loads((finished / "campaign.json").read_text())
    assert_same_campaign(copy, finished)


def test_history_csv_is_whole_or_absent(tmp_path, monkeypatch):
    import csv

    import smigc
    from smigc.scenario import scenario_from_dict

    result = smigc.simulate(scenario_from_dict({"simulation": {"duration_s": 0.5}}))
    path = tmp_path / "history.csv"
    result.write_csv(path)
    whole = path.read_text()
    assert len(whole.splitlines()) == len(result.time_s) + 1
    real = csv.writer

    class FullDisk:
        def __init__(self, fh):
            self.inner, self.rows = real(fh), 0

        def writerow(self, row):
            self.rows += 1
            if self.rows > 10:
                raise OSError(errno.ENOSPC, "No space left on device")
            self.inner.writerow(row)

    monkeypatch.setattr(csv, "writer", FullDisk)
    with pytest.raises(OSError):
        result.write_csv(path)
    assert path.read_text() == whole
    with pytest.raises(OSError):
        result.write_csv(tmp_path / "new.csv")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["history.csv"]


# --- one campaign at a time ---------------------------------------------------------------


def test_a_second_campaign_into_a_folder_in_use_is_refused(copy, finished, spec, flown, capsys):
    (copy / "results.parquet").unlink()
    chunk(copy, 3).unlink()
    fd = os.open(copy / mc.LOCK_FILE, os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # what the first campaign holds while it runs
        assert run(*campaign_args(spec, copy, "--resume")) == 2
        line = one_line(capsys.readouterr().err)
        assert f"--out {copy} is in use" in line
        assert flown == [] and not chunk(copy, 3).exists()
    finally:
        os.close(fd)
    assert run(*campaign_args(spec, copy, "--resume")) == 0  # released: the next one runs
    assert flown == [3]
    assert_same_campaign(copy, finished)


# --- memory ------------------------------------------------------------------------------------


def test_an_n_whose_results_cannot_fit_is_refused_before_anything_compiles(tmp_path, monkeypatch, capsys):
    def no_compile(*args, **kwargs):
        raise AssertionError("compiled before refusing --n")

    monkeypatch.setattr(cli.common, "prepare", no_compile)
    out = tmp_path / "huge"
    assert run("paper-dispersed", "--n", "99999999999999999999", "--out", out) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith("smigc: error: --n 99,999,999,999,999,999,999:") and "memory" in line
    assert not out.exists()


def test_the_memory_check_compares_with_what_is_available(monkeypatch, finished):
    monkeypatch.setattr(campaign_files, "available_memory_bytes", lambda: 10 * 10**9)
    mc.check_memory(3 * 10**6, "--n 3,000,000")  # 7.5 GB of 8 usable: fits
    with pytest.raises(ValueError, match=r"^--n 4,000,000: 4,000,000 result rows need about 10 GB"):
        mc.check_memory(4 * 10**6, "--n 4,000,000")
    monkeypatch.setattr(campaign_files, "available_memory_bytes", lambda: None)
    mc.check_memory(10**12, "--n")  # unknown: no refusal
    frame = results(finished)
    assert mc.ROW_BYTES >= 2 * frame.memory_usage(deep=True).sum() / len(frame)  # a row held twice at least


def test_available_memory_is_positive_and_below_the_machine():
    available = mc.available_memory_bytes()
    total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    assert available is not None and 0 < available <= total


def test_an_envelope_grid_that_cannot_fit_is_refused_naming_its_cells(monkeypatch):
    from smigc.studies import envelope

    monkeypatch.setattr(campaign_files, "available_memory_bytes", lambda: 10**8)
    with pytest.raises(ValueError, match=r"^250,000 cells x 2 laws: 500,000 result rows need about"):
        envelope.build_grid(
            "paper", ["smigc", "ppg-di"], ["geometry.los_bearing_deg=0:499:1", "geometry.range_m=1000:1499:1"]
        )


def test_an_envelope_chunk_copied_over_another_is_flown_again(tmp_path):
    from smigc.studies.envelope import BEARING_PATH, run_envelope

    axes = {BEARING_PATH: [0.0, 45.0, 90.0, 135.0]}
    kw = {"duration_s": 3.0, "workers": 0, "chunk_size": 2, "figures": False}
    out = tmp_path / "env"
    whole = run_envelope("paper", ["smigc"], axes, out=out, **kw)
    shutil.copyfile(chunk(out, 0), chunk(out, 1))
    heard = []
    from smigc.studies.envelope import build_grid, fly_grid

    grid = build_grid("paper", ["smigc"], axes, duration_s=3.0, chunk_size=2)
    resumed = fly_grid(grid, out=out, workers=0, resume=True, figures=False, report=heard.append)
    assert any(f"{chunk(out, 1)} holds chunk 0" in line and "flying chunk 1 again" in line for line in heard), heard
    pd.testing.assert_frame_equal(resumed.frame, whole.frame)
