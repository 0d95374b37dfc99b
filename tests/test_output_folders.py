"""Default output folders stay inside ``out/`` (or the folder named with ``--out``) whatever the names.

A scenario's ``name`` and a law's ``name`` are the user's text; ``run``, ``compare``,
``montecarlo``, ``replay``, ``envelope`` and ``acmi`` build default file names from them.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from law_sources import level_law
from smigc import cli
from smigc.outputs.acmi import default_acmi_path
from smigc.outputs.rundir import FOLDER_NAME_CHARS, RunFolder, safe_folder_name

HOSTILE = [
    "../../../x",
    "/tmp/smigc-escape",
    "a/b",
    "a\\b",
    "..",
    ".",
    "...",
    "",
    "  ",
    "C:\\temp\\x",
    "~/x",
    "x/../../y",
    ".hidden",
    "nul\x00byte",
    "line\nbreak",
    "x" * 300,
    "é" * 300,
]


@pytest.mark.parametrize("name", ["paper", "paper-dispersed", "lead-pursuit", "smigc-sta", "My run 2", "héllo_v1.2+b"])
def test_readable_names_are_kept(name):
    assert safe_folder_name(name) == name


@pytest.mark.parametrize("name", HOSTILE)
def test_any_name_becomes_one_harmless_path_component(name, tmp_path):
    safe = safe_folder_name(name)
    assert safe and Path(safe).name == safe and not Path(safe).is_absolute()
    assert ".." not in safe and not safe.startswith(".") and "/" not in safe and "\\" not in safe
    assert len(safe) <= FOLDER_NAME_CHARS and all(c.isprintable() for c in safe)
    assert (tmp_path / safe).resolve().parent == tmp_path.resolve()
    (tmp_path / safe).mkdir()  # a file system takes it


def test_hostile_names_keep_their_letters():
    assert safe_folder_name("../../../x") == "x"
    assert safe_folder_name("/tmp/smigc-escape") == "tmp_smigc-escape"
    assert safe_folder_name("a/b") == "a_b"
    assert safe_folder_name("..") == "unnamed" and safe_folder_name("", fallback="scenario") == "scenario"


def _files_under(root: Path) -> set[Path]:
    return {p for p in root.rglob("*") if p.is_file()}


@pytest.fixture
def deep_cwd(tmp_path, monkeypatch):
    """A working folder three levels below ``tmp_path``: ``../../../x`` from it is still in ``tmp_path``."""
    cwd = tmp_path / "a" / "b" / "c"
    cwd.mkdir(parents=True)
    monkeypatch.chdir(cwd)
    return cwd


def _scenario(folder: Path, name: str) -> Path:
    path = folder / "short.toml"
    path.write_text(f"name = {json.dumps(name)}\n[simulation]\nduration_s = 0.3\n")
    return path


@pytest.mark.parametrize("name", ["../../../x", "/ABS"])
def test_run_writes_inside_out_whatever_the_scenario_name(deep_cwd, tmp_path, name, capsys):
    name = str(tmp_path / "escaped") if name == "/ABS" else name
    scenario = _scenario(tmp_path, name)
    before = _files_under(tmp_path)
    assert cli.main(["run", str(scenario)]) == 0
    written = _files_under(tmp_path) - before
    assert written and all(deep_cwd / "out" in p.parents for p in written), sorted(written)
    folder = deep_cwd / "out" / f"{safe_folder_name(name)}-smigc"
    assert (folder / "history.csv").is_file() and f"wrote {Path('out') / folder.name}/" in capsys.readouterr().out
    assert not (tmp_path / "escaped").exists() and not (tmp_path / "x-smigc").exists()


def test_run_and_compare_write_inside_out_whatever_the_law_name(deep_cwd, tmp_path, capsys):
    law = tmp_path / "escaping_law.py"
    law.write_text(level_law("../../escaping-law", cls="Escaping"))
    scenario = _scenario(tmp_path, "../../../x")
    before = _files_under(tmp_path)
    assert cli.main(["run", str(scenario), "--controller", f"{law}:Escaping"]) == 0
    assert (deep_cwd / "out" / "x-escaping-law" / "history.csv").is_file()
    assert cli.main(["compare", str(scenario), "--controllers", f"smigc,{law}:Escaping"]) == 0
    compare = deep_cwd / "out" / "x-compare"
    assert (compare / "escaping-law" / "history.csv").is_file() and (compare / "smigc" / "history.csv").is_file()
    summary = json.loads((compare / "summary.json").read_text())
    assert set(summary) == {"smigc", "../../escaping-law"}  # the law keeps its name; only its folder is safe
    written = _files_under(tmp_path) - before
    assert all(deep_cwd / "out" in p.parents for p in written), sorted(written)
    # with --out the law's subfolder stays inside --out too
    assert cli.main(["compare", str(scenario), "--controllers", f"smigc,{law}:Escaping", "--out", "given"]) == 0
    assert (deep_cwd / "given" / "escaping-law" / "history.csv").is_file()
    assert not (deep_cwd.parent / "escaping-law").exists()
    capsys.readouterr()


def test_montecarlo_default_folder_is_inside_out(deep_cwd, tmp_path, monkeypatch, capsys):
    """The campaign itself is flown elsewhere in the suite; here only the folder handed to it matters."""
    from smigc.studies import montecarlo as mc

    seen = []

    def execute(campaign, out, **_):
        seen.append(Path(out))
        return {"by_controller": {}, "wall_time_s": 0.0}

    monkeypatch.setattr(cli.common, "prepare", lambda *a, **k: None)
    monkeypatch.setattr(mc, "execute", execute)
    for name, folder in [("../../../x", "x-montecarlo"), (str(tmp_path / "escaped"), None)]:
        scenario = _scenario(tmp_path, name)
        assert cli.main(["montecarlo", str(scenario), "--n", "2"]) == 0
        folder = folder or f"{safe_folder_name(name)}-montecarlo"
        assert seen[-1] == Path("out") / folder
        assert (deep_cwd / seen[-1]).resolve().parent == (deep_cwd / "out").resolve()
    capsys.readouterr()


def test_default_acmi_file_stays_in_the_folder(tmp_path):
    for name in HOSTILE:
        run = RunFolder(kind="run", path=tmp_path, summary={}, scenario={"name": name})
        for zipped in (False, True):
            path = default_acmi_path(run, zipped)
            assert path.parent == tmp_path and path.name.endswith(".zip.acmi" if zipped else ".acmi")
            assert path.name.startswith(safe_folder_name(name or tmp_path.name))
    assert default_acmi_path(RunFolder("run", tmp_path, {}, {"name": "paper"})).name == "paper.acmi"


class _Stop(Exception):
    """Raised by a stand-in for the flight, once the folder it was handed is known."""


def test_envelope_default_folder_is_inside_out(deep_cwd, tmp_path, monkeypatch):
    from smigc.cli import envelope

    seen = []

    def fly_grid(grid, out, **_):
        seen.append(Path(out))
        raise _Stop

    monkeypatch.setattr(cli.common, "prepare", lambda *a, **k: None)
    monkeypatch.setattr(envelope, "fly_grid", fly_grid)
    scenario = _scenario(tmp_path, "../../../x")
    with pytest.raises(_Stop):
        cli.main(["envelope", str(scenario), "--bearing", "0,10", "--controllers", "smigc"])
    assert seen == [Path("out") / "x-envelope"]
