"""What keeps a run folder whole: one writer at a time, an identity, rows that follow their header.

- **One writer.** ``FolderLock`` takes an exclusive ``flock`` on the run folder itself (not on a
  file inside it), so that a second process on the same folder is refused at once and nothing
  is added to the folder: committed run folders, and the rule that a non-empty folder without
  a run is refused, stay as they are. The lock goes with its process, however it ends. POSIX
  only (``fcntl``), as the rest of the toolkit's file handling assumes.
- **Identity.** A run folder records in ``identity.json`` the command that made it, its seed
  and a content hash of the inputs it reads (``content_hash`` of the demos an IRL run trains
  on); config.json holds its config. Every checkpoint carries the same identity and the
  config, so a checkpoint of another seed, config, command or demos is refused.
- **Rows by name.** ``csv_row`` writes a row under the file's own header, so a header in
  another order still gets every value under its name; a header that lacks a column today's
  code writes is refused with the ``migrate-metrics`` command that adds it (``add_columns``).
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import io
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mujoco_exp.csvrows import complete_rows
from toytree.errors import UserError

IDENTITY_FILE = "identity.json"


class FolderLock:
    """An exclusive, non-blocking lock on a folder, held until ``release`` or process exit.

    Per process, not per object: locks of one process on one folder share one ``flock``
    (counted), so that code which opens a run folder inside a call that has opened it already
    (a transfer run around ``train_expert``) is not refused as a second writer."""

    _held: ClassVar[dict[tuple[int, int], list[int]]] = {}  # (device, inode): [fd, count]

    def __init__(self, folder: Path):
        stat = os.stat(folder)
        self.key: tuple[int, int] | None = (stat.st_dev, stat.st_ino)
        if self.key in self._held:
            self._held[self.key][1] += 1
            return
        fd = os.open(folder, os.O_RDONLY)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            self.key = None
            raise UserError(
                f"{folder} is being written by another process (one run folder, one writer); "
                "wait for it to end or use another --out"
            ) from None
        self._held[self.key] = [fd, 1]

    def release(self) -> None:
        if self.key is None:
            return
        held = self._held[self.key]
        held[1] -= 1
        if held[1] == 0:
            os.close(held[0])  # closing the descriptor drops the lock
            del self._held[self.key]
        self.key = None

    # A run that ends in an exception drops its folder with the traceback, and the lock then.
    __del__ = release


def content_hash(arrays: Mapping[str, np.ndarray]) -> str:
    """sha256 of named arrays (names, dtypes, shapes and bytes): the same for the same content
    whatever file format or compression carried it."""
    digest = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}:{a.dtype.str}:{a.shape};".encode())
        digest.update(a.tobytes())
    return digest.hexdigest()


def same_stream(rng_state: dict[str, Any], seed: int, stream: int) -> bool:
    """Whether a numpy PCG64 generator's ``bit_generator.state`` comes from
    ``default_rng([seed, stream])``: its increment is fixed by the seed and stays as it draws,
    so even a checkpoint that carries no identity tells which seed made it."""
    fresh = np.random.default_rng([seed, stream]).bit_generator.state
    return rng_state.get("bit_generator") == fresh["bit_generator"] and (
        rng_state["state"]["inc"] == fresh["state"]["inc"]
    )


def differences(
    old: Mapping[str, Any],
    new: Mapping[str, Any],
    ignore: tuple[str, ...] = (),
    defaults: Mapping[str, Any] | None = None,
) -> list[str]:
    """The keys whose values differ, but ``ignore``; a key absent from ``old`` counts as its
    entry in ``defaults`` (a config field added after the run was made, at its default)."""
    defaults = defaults or {}
    return sorted(
        k
        for k in set(old) | set(new)
        if k not in ignore and old.get(k, defaults.get(k)) != new.get(k)
    )


def header(path: Path) -> list[str] | None:
    """The column names of a metrics.csv, or None when there is no file or no header yet."""
    if not path.exists():
        return None
    with open(path, newline="") as f:
        return next(csv.reader(f), None)


def csv_row(path: Path, row: Mapping[str, str]) -> bytes:
    """``row`` as CSV bytes under ``path``'s header (with the header for a new file); refuses
    (``UserError``) a header that lacks one of ``row``'s columns, before anything is written.
    Columns of the header that ``row`` lacks (written by another version) stay empty."""
    columns = header(path)
    buf = io.StringIO()
    if columns is None:
        columns = list(row)
        csv.writer(buf).writerow(columns)
    missing = [k for k in row if k not in columns]
    if missing:
        raise UserError(
            f"{path} has no column {', '.join(missing)}, which this version writes (the file "
            "was made by another version); nothing was written. Add them, empty for the rows "
            f"it holds, with: python -m mujoco_exp migrate-metrics {path.parent} "
            f"--add {','.join(missing)}"
        )
    csv.DictWriter(buf, fieldnames=columns, restval="").writerow(row)
    return buf.getvalue().encode()


def add_columns(path: Path, columns: list[str]) -> bytes:
    """metrics.csv with ``columns`` appended to its header, empty in every row it holds."""
    names = header(path)
    if names is None:
        raise UserError(f"{path} has no header to migrate")
    taken = [c for c in columns if c in names]
    if taken or not all(columns):
        raise UserError(
            f"{path} has the column {', '.join(taken)} already"
            if taken
            else "--add needs comma-separated column names"
        )
    rows = complete_rows(path)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=names + columns, restval="")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue().encode()
