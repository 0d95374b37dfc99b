"""Files written whole or not at all.

Every file smigc writes goes through :func:`replacing`: the writer fills a temporary file in
the target's folder, which is renamed over the target (``os.replace``, atomic within one
file system) only once the writer returned. A full disk, an error or Ctrl-C part-way leaves
the previous file (or none) and no temporary behind; only a kill -9 or a power cut can leave
a temporary, which :func:`remove_temporaries` clears (``.NAME.XXXXXXXXXXXX.tmp.EXT``: hidden,
so that a folder's listing and globs such as ``chunk-*.parquet`` never see one). The rename
is not followed by an fsync: a power cut may still lose the last files written, never
truncate them on the file systems that order a rename after its data (ext4, xfs, btrfs).
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
from collections.abc import Iterator
from pathlib import Path

TMP_MARK = ".tmp"
_TEMPORARY = re.compile(r"^\..+\.[0-9a-f]{12}\.tmp(\.[^.]*)?$")


@contextlib.contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """A temporary path to write ``path``'s new content to; renamed to ``path`` on success.

    The temporary keeps ``path``'s suffix, so that writers which choose a format by it
    (matplotlib's ``savefig``) write the same format. An ``OSError`` (a full disk) comes out
    naming ``path``, for a one-line message that says which file was not written.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(6)}{TMP_MARK}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:
        _remove(tmp)
        text = f"cannot write {path}: {exc.strerror or exc}"
        raise (OSError(exc.errno, text) if exc.errno is not None else OSError(text)) from exc
    except BaseException:
        _remove(tmp)
        raise


def _remove(tmp: Path) -> None:
    with contextlib.suppress(OSError):
        tmp.unlink()


def write_text(path: str | Path, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` whole (see :func:`replacing`)."""
    with replacing(path) as tmp:
        tmp.write_text(text, encoding=encoding)


def remove_temporaries(folder: str | Path) -> None:
    """Delete the temporaries a killed writer left in ``folder`` (only call it while no
    writer of this folder runs: a campaign holds its folder's lock)."""
    for tmp in Path(folder).glob(f".*{TMP_MARK}*"):
        if _TEMPORARY.match(tmp.name):
            with contextlib.suppress(OSError):
                tmp.unlink()
