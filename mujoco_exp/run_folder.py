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
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch

from mujoco_exp.csvrows import complete_rows
from mujoco_exp.integrity import (
    IDENTITY_FILE,
    FolderLock,
    add_columns,
    csv_row,
    differences,
)
from mujoco_exp.results import STOPPED_FILE
from toytree.errors import UserError

# Why a folder's demos hash can differ, for the message that refuses it.
_INPUT_HINT = " (the demos file's content changed since the run started)"


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Replace ``path`` by ``data`` whole or not at all. A write the disk refuses (full, read
    only, over quota) is a ``UserError`` that leaves the old file as it was and removes the
    temporary one."""
    tmp = path.with_name(path.name + ".tmp")
    try:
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
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise UserError(f"cannot write {path}: {e.strerror or e}; the old file is kept") from None


def atomic_write_json(path: Path, obj: Any) -> None:
    atomic_write_bytes(path, (json.dumps(obj, indent=2, sort_keys=True) + "\n").encode())


class RunDir:
    """A run folder bound to one configuration."""

    def __init__(
        self,
        path: str | Path,
        config: Any,
        kind: str,
        mutable: tuple[str, ...] = (),
        inputs: dict[str, str] | None = None,
    ):
        """``mutable`` names the fields that may change between sessions without changing the
        run's results: its budget (steps, iterations) and how often it checkpoints. ``inputs``
        names content hashes of what the run reads (``demos_sha256``), part of its identity.

        Takes the folder's lock (``integrity.FolderLock``: one writer; ``release`` it, or end
        the process) and refuses (``UserError``) a folder another process writes, one it cannot
        write, a file, a non-empty folder holding no run, a run of another config and one of
        other inputs, before anything is written. A folder made before identities existed has
        no identity.json: it is accepted, and its identity is recorded with its next
        checkpoint (``save``), so that runs in progress resume under this code."""
        self.path = Path(path)
        self.mutable = mutable
        self.identity = {"command": kind, "seed": getattr(config, "seed", None), **(inputs or {})}
        self.identity_file = self.path / IDENTITY_FILE
        self.lock: FolderLock | None = None
        self.config = config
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
            new = not self.path.exists()
            self.path.mkdir(parents=True, exist_ok=True)
            self.lock = FolderLock(self.path)  # before any check, so no other writer races it
            if self.config_file.exists():
                self.check_config(mutable)
                self.check_identity()
                self.check_writable()
            else:
                if not new and any(self.path.iterdir()):
                    raise UserError(f"{self.path} is not empty and holds no run; use another --out")
                self.check_writable()
                atomic_write_json(self.identity_file, self.identity)
                atomic_write_json(self.config_file, self.config_dict)
        except OSError as e:
            self.release()
            raise UserError(f"cannot write the run folder {self.path}: {e.strerror or e}") from None
        except BaseException:
            self.release()
            raise

    def release(self) -> None:
        """Let another process write the folder (the lock also ends with the process)."""
        if self.lock is not None:
            self.lock.release()
            self.lock = None

    def check_identity(self) -> None:
        """Refuse a folder made from other inputs (re-recorded demos at the same path)."""
        if not self.identity_file.exists():
            return  # made before identities existed: recorded by ``save``
        try:
            old = json.loads(self.identity_file.read_text())
        except (OSError, ValueError) as e:
            raise UserError(f"{self.identity_file} is unreadable: {e}") from None
        diff = differences(old if isinstance(old, dict) else {}, self.identity)
        if diff:
            raise UserError(
                f"{self.path} holds a run made from other inputs (differs in: "
                f"{', '.join(diff)}{_INPUT_HINT if 'demos_sha256' in diff else ''}); "
                "use another --out"
            )

    def check_config(self, mutable: tuple[str, ...]) -> None:
        try:
            old = json.loads(self.config_file.read_text())
        except (OSError, ValueError) as e:
            raise UserError(f"{self.config_file} is unreadable: {e}") from None
        if not isinstance(old, dict):
            raise UserError(f"{self.config_file} is unreadable: not a JSON object")
        diff = self.config_differences(old)
        if diff:
            raise UserError(
                f"{self.path} holds a run with a different config "
                f"(differs in: {', '.join(diff)}); use another --out"
            )
        self.stale_config = old != self.config_dict

    def config_differences(self, old: dict[str, Any]) -> list[str]:
        """The fields but the mutable ones in which the config ``old`` differs from this one's."""
        # A field added after the run was made is absent from its config.json; it counts as
        # its default, which is how the run was made (a new option never changes the default).
        defaults = {f.name: f.default for f in dataclasses.fields(self.config)}
        return differences(old, self.config_dict, self.mutable, defaults)

    def check_writable(self) -> None:
        """Fail now rather than after the first unit of work (OSError if the folder is not
        writable: read-only, or on a file system that refuses new files)."""
        with tempfile.TemporaryFile(dir=self.path):
            pass

    def rows(self) -> list[dict[str, str]]:
        return complete_rows(self.metrics)

    @property
    def stopped_file(self) -> Path:
        """``STOPPED_FILE``: why a guard stopped the run, after how many iterations (a report
        tells such a run from one still going)."""
        return self.path / STOPPED_FILE

    def mark_stopped(self, iterations_done: int, reason: str) -> None:
        atomic_write_json(self.stopped_file, {"iterations_done": iterations_done, "reason": reason})

    def append_row(self, row: dict[str, Any]) -> None:
        """Append ``row`` under the file's header, by column name (``integrity.csv_row``). The
        file is rewritten whole (a temporary file, then a rename: it is small), so a full disk
        or a kill leaves the rows as they were, never half a row."""
        old = self.metrics.read_bytes() if self.metrics.exists() else b""
        line = csv_row(self.metrics, {k: _fmt(v) for k, v in row.items()})
        atomic_write_bytes(self.metrics, old + line)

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
        """A checkpoint that counts ``n_rows`` rows and carries the run's identity and config."""
        buf = io.BytesIO()
        identity = {**self.identity, "config": self.config_dict}
        torch.save({**state, "n_rows": n_rows, "identity": identity}, buf)
        atomic_write_bytes(self.checkpoint, buf.getvalue())
        if not self.identity_file.exists():  # a folder made before identities: recorded now
            atomic_write_json(self.identity_file, self.identity)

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

    def load(self, key: str, restore: Callable[[Any], None]) -> dict[str, Any] | None:
        """The last checkpoint, or None for a new run. The checkpoint must be this run's (its
        identity and config match) and hold ``key``; ``restore(state[key])`` loads it into the
        caller's objects. Only then is the folder written: rows after the checkpoint dropped
        from metrics.csv, a grown budget in config.json. A folder made before identities
        existed has a checkpoint without one, taken as the folder's own unless it does not
        ``restore``; its identity is recorded with its next checkpoint (``save``)."""
        if not self.checkpoint.exists():
            self.commit(0)
            return None
        try:
            state = torch.load(self.checkpoint, weights_only=False, map_location="cpu")
        except Exception as e:  # any unpickling failure means the file is corrupt
            raise UserError(f"checkpoint {self.checkpoint} is corrupt: {e}") from None
        if not isinstance(state, dict) or not isinstance(state.get("n_rows"), int):
            raise UserError(f"checkpoint {self.checkpoint} is corrupt: no row count")
        identity = state.get("identity")
        if identity is not None:
            self.check_checkpoint_identity(identity)
        elif self.identity_file.exists():  # the folder's own checkpoints all carry it
            raise UserError(
                f"checkpoint {self.checkpoint} carries no identity, so it is not this run's; "
                "nothing was changed"
            )
        elif key not in state:
            raise UserError(
                f"checkpoint {self.checkpoint} was written by another command (it holds no "
                f"{key!r} state); nothing was changed"
            )
        if state["n_rows"] > len(self.rows()):
            raise UserError(
                f"{self.metrics} holds {len(self.rows())} rows but the checkpoint "
                f"counts {state['n_rows']}: the run folder is damaged"
            )
        if identity is not None:  # our own checkpoint: a failure to restore it is a bug
            restore(state[key])
        else:
            try:
                restore(state[key])
            except UserError as e:  # a check of the restoring code: another seed's stream
                raise UserError(f"checkpoint {self.checkpoint}: {e}") from None
            except (KeyError, RuntimeError, ValueError, TypeError) as e:
                raise UserError(
                    f"checkpoint {self.checkpoint} does not fit this run ({type(e).__name__}: "
                    f"{e}); nothing was changed"
                ) from None
        self.commit(state["n_rows"])
        return state

    def check_checkpoint_identity(self, identity: Any) -> None:
        if not isinstance(identity, dict):
            raise UserError(f"checkpoint {self.checkpoint} is corrupt: its identity is no dict")
        where = f"checkpoint {self.checkpoint}"
        if identity.get("command") != self.identity["command"]:
            raise UserError(
                f"{where} was written by {identity.get('command')!r}, not by "
                f"{self.identity['command']!r}; nothing was changed"
            )
        diff = differences({k: v for k, v in identity.items() if k != "config"}, self.identity)
        shown = [
            f"seed {identity.get('seed')}, this run's {self.identity['seed']}" if k == "seed" else k
            for k in diff
        ]
        # The config's seed and kind are the identity's seed and command, named above.
        config = self.config_differences(identity.get("config", {}))
        shown += [f"config {k}" for k in config if k not in ("seed", "kind")]
        if shown:
            raise UserError(
                f"{where} belongs to another run (differs in: {'; '.join(shown)}); "
                "nothing was changed"
            )

    def commit(self, n_rows: int) -> None:
        """Write what a run that has loaded and matched may write (see ``load``)."""
        self.keep_rows(n_rows)
        if self.stale_config:
            atomic_write_json(self.config_file, self.config_dict)
            self.stale_config = False


def migrate_metrics(folder: str | Path, columns: list[str]) -> Path:
    """``migrate-metrics``: add ``columns`` to the header of a run folder's metrics.csv, empty
    in the rows it holds, so that a run whose file an older version wrote can resume (its rows
    are then appended by name). Takes the folder's lock; returns the file."""
    metrics = Path(folder) / "metrics.csv"
    if not metrics.is_file():
        raise UserError(f"{metrics} not found")
    lock = FolderLock(metrics.parent)
    try:
        atomic_write_bytes(metrics, add_columns(metrics, columns))
    finally:
        lock.release()
    return metrics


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
