"""Run folders: config.json, metrics.csv (one row per finished unit of work) and checkpoint.pt.

Crash safety (kill -9 at any moment): every file is written to a temporary name, fsynced and
renamed over the old one, so a reader sees the old file or the new one, never half of one. A
metrics row is appended and fsynced *before* the checkpoint that counts it; the checkpoint
records how many rows it has seen. On resume, rows beyond that count (written after the last
checkpoint) are dropped and recomputed, so no row is lost or duplicated.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import torch

from toytree.errors import UserError


def atomic_write_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    dir_fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


def atomic_write_json(path: Path, obj: Any) -> None:
    atomic_write_bytes(path, (json.dumps(obj, indent=2, sort_keys=True) + "\n").encode())


STOPPED_FILE = "stopped.json"


class RunDir:
    """A run folder bound to one configuration."""

    def __init__(self, path: str | Path, config: Any, kind: str, mutable: tuple[str, ...] = ()):
        """``mutable`` names the fields that may change between sessions without changing the
        run's results: its budget (steps, iterations) and how often it checkpoints.

        Refuses (``UserError``) a folder it cannot write, a file, a non-empty folder holding no
        run and a run of another config, before anything is written."""
        self.path = Path(path)
        self.config_dict = {"kind": kind, **dataclasses.asdict(config)}
        self.config_dict.pop("out", None)
        self.metrics = self.path / "metrics.csv"
        self.checkpoint = self.path / "checkpoint.pt"
        self.config_file = self.path / "config.json"
        # A changed budget is written to config.json only once the checkpoint has loaded, so
        # a run that cannot continue leaves its folder byte for byte as it was.
        self.stale_config = False
        if self.path.exists() and not self.path.is_dir():
            raise UserError(f"--out {self.path} is a file, not a folder")
        try:
            if self.config_file.exists():
                self.check_config(mutable)
                self.check_writable()
            else:
                if self.path.exists() and any(self.path.iterdir()):
                    raise UserError(f"{self.path} is not empty and holds no run; use another --out")
                self.path.mkdir(parents=True, exist_ok=True)
                self.check_writable()
                atomic_write_json(self.config_file, self.config_dict)
        except OSError as e:
            raise UserError(f"cannot write the run folder {self.path}: {e.strerror or e}") from None

    def check_config(self, mutable: tuple[str, ...]) -> None:
        try:
            old = json.loads(self.config_file.read_text())
        except (OSError, ValueError) as e:
            raise UserError(f"{self.config_file} is unreadable: {e}") from None
        if not isinstance(old, dict):
            raise UserError(f"{self.config_file} is unreadable: not a JSON object")
        diff = sorted(
            k
            for k in set(old) | set(self.config_dict)
            if old.get(k) != self.config_dict.get(k) and k not in mutable
        )
        if diff:
            raise UserError(
                f"{self.path} holds a run with a different config "
                f"(differs in: {', '.join(diff)}); use another --out"
            )
        self.stale_config = old != self.config_dict

    def check_writable(self) -> None:
        """Fail now rather than after the first unit of work (OSError if the folder is not
        writable: read-only, or on a file system that refuses new files)."""
        with tempfile.TemporaryFile(dir=self.path):
            pass

    def rows(self) -> list[dict[str, str]]:
        if not self.metrics.exists():
            return []
        with open(self.metrics, newline="") as f:
            return list(csv.DictReader(f))

    @property
    def stopped_file(self) -> Path:
        """``STOPPED_FILE``: why a guard stopped the run, after how many iterations (a report
        tells such a run from one still going)."""
        return self.path / STOPPED_FILE

    def mark_stopped(self, iterations_done: int, reason: str) -> None:
        atomic_write_json(self.stopped_file, {"iterations_done": iterations_done, "reason": reason})

    def append_row(self, row: dict[str, Any]) -> None:
        new = not self.metrics.exists() or self.metrics.stat().st_size == 0
        with open(self.metrics, "a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(row))
            if new:
                writer.writeheader()
            writer.writerow({k: _fmt(v) for k, v in row.items()})
            f.flush()
            os.fsync(f.fileno())

    def keep_rows(self, n: int) -> None:
        """Drop the rows after the first ``n`` (those written after the last checkpoint)."""
        rows = self.rows()
        if len(rows) == n:
            return
        buf = io.StringIO()
        if rows:
            writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
            writer.writeheader()
            writer.writerows(rows[:n])
        atomic_write_bytes(self.metrics, buf.getvalue().encode() if n else b"")

    def save(self, state: dict[str, Any], n_rows: int) -> None:
        buf = io.BytesIO()
        torch.save({**state, "n_rows": n_rows}, buf)
        atomic_write_bytes(self.checkpoint, buf.getvalue())

    def finished_without_checkpoint(self, held: str | None, finished: bool) -> bool:
        """For a folder that holds results (``held`` says which) but no checkpoint.pt, as a
        finished run is committed: True if the run is finished, so the caller leaves it as it
        is; a ``UserError`` if not, since it cannot be resumed and starting it over would
        overwrite what it holds. False when there is a checkpoint or nothing is held."""
        if held is None or self.checkpoint.exists():
            return False
        if finished:
            return True
        raise UserError(
            f"{self.path} holds {held} but no checkpoint.pt, so it cannot be resumed; "
            "use another --out"
        )

    def load(self) -> dict[str, Any] | None:
        """The last checkpoint (rows after it dropped from metrics.csv), or None for a new run."""
        if not self.checkpoint.exists():
            self.keep_rows(0)
            self.write_config_if_stale()
            return None
        try:
            state = torch.load(self.checkpoint, weights_only=False, map_location="cpu")
        except Exception as e:  # any unpickling failure means the file is corrupt
            raise UserError(f"checkpoint {self.checkpoint} is corrupt: {e}") from None
        if not isinstance(state, dict) or not isinstance(state.get("n_rows"), int):
            raise UserError(f"checkpoint {self.checkpoint} is corrupt: no row count")
        if state["n_rows"] > len(self.rows()):
            raise UserError(
                f"{self.metrics} holds {len(self.rows())} rows but the checkpoint "
                f"counts {state['n_rows']}: the run folder is damaged"
            )
        self.keep_rows(state["n_rows"])
        self.write_config_if_stale()
        return state

    def write_config_if_stale(self) -> None:
        if self.stale_config:
            atomic_write_json(self.config_file, self.config_dict)
            self.stale_config = False


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else str(v)
    return str(v)


class Diverged(UserError):
    """Training diverged: the run stops before it writes the iteration (one line, exit 2)."""


def check_finite(values: dict[str, float], where: str) -> None:
    """Stop a diverged run before it writes anything (the last good checkpoint stays)."""
    bad = [k for k, v in values.items() if not math.isfinite(v)]
    if bad:
        raise Diverged(
            f"training diverged ({', '.join(bad)} is NaN or inf) {where}; "
            "the last good checkpoint is kept"
        )
