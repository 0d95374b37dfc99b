"""One law file loaded both ways, ``path/file.py:Class`` and ``import file``, in either order.

numba's on-disk cache is keyed by the source file, but an entry holds the name of the module
the step was compiled in; both routes once shared one entry, and whichever came second failed
with "No module named ...". Each order runs in fresh processes (the cache is on disk) against
a copy of the example law in its own folder, so its cache starts empty; the copy's step calls
a cached helper of its own, whose entry must not be shared either; in one case the step is
compiled for its signature when the file is imported.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "laws" / "lead_pursuit.py"
SHORT_TOML = 'name = "short"\n[simulation]\nduration_s = 0.3\n'
LAST_LINE = "    return OK if solve3(Bf, rhs, cmd_deg) else SINGULAR\n"
OWN_HELPER = """

@njit(cache=True)
def own_helper(code):
    return code
"""
BY_IMPORT = """
import sys
sys.path.insert(0, ".")
import smigc
from lead_pursuit import LeadPursuit
result = smigc.simulate("short.toml", LeadPursuit())
print("import route:", result.status.name, result.controller)
"""


def _by_path(folder: Path) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "smigc", "run", "short.toml", "--controller", "lead_pursuit.py:LeadPursuit"]
    return subprocess.run(cmd + ["--out", "out"], cwd=folder, capture_output=True, text=True, timeout=600)


def _by_import(folder: Path) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-c", BY_IMPORT]
    return subprocess.run(cmd, cwd=folder, capture_output=True, text=True, timeout=600)


EAGER = ("@njit(cache=True)\ndef lead_pursuit_step", "@njit(LAW_SIGNATURE, cache=True)\ndef lead_pursuit_step")
"""The step compiled when the file is imported, for the signature (numba then refuses to compile more)."""


@pytest.mark.parametrize(
    ("order", "eager"), [(("path", "import"), False), (("import", "path"), False), (("path", "import"), True)]
)
def test_a_law_file_loads_by_path_and_by_import_in_either_order(tmp_path, order, eager):
    source = EXAMPLE.read_text()
    assert LAST_LINE in source and EAGER[0] in source
    source = source.replace(LAST_LINE, LAST_LINE.replace("return ", "return own_helper(").rstrip() + ")\n")
    if eager:  # the helper must exist before the step compiles
        source = "from smigc.laws import LAW_SIGNATURE\n" + source.replace(EAGER[0], OWN_HELPER + "\n\n" + EAGER[1])
    else:
        source += OWN_HELPER
    (tmp_path / "lead_pursuit.py").write_text(source)
    (tmp_path / "short.toml").write_text(SHORT_TOML)
    routes = {"path": _by_path, "import": _by_import}
    for route in order:
        proc = routes[route](tmp_path)
        assert proc.returncode == 0, f"{route} route after {order}: {proc.stderr[-2000:]}"
        assert "LawError" not in proc.stderr and "No module named" not in proc.stderr
        if route == "import":
            assert "import route: COMPLETED lead-pursuit" in proc.stdout
        else:
            assert "lead-pursuit on 'short': completed" in proc.stdout
