"""``sweep``: env x method x seed IRL runs, each its own resumable run folder.

The grid becomes a list of ``IRLConfig`` tasks; a *backend* runs them. ``local`` runs them in
separate processes on this machine, one torch thread each, at most ``jobs`` at a time (default:
the core count). ``ray`` runs each as a one-CPU Ray task: on an existing cluster with
``--address auto`` (or the head's ``HOST:PORT``), else on a local Ray started with this machine's
cores; run folders are written by the workers, so on a cluster ``--out`` must be a path every
node sees (a shared filesystem). A backend is any class taking ``address`` with
``run(tasks, jobs) -> list[str]``, registered in ``BACKENDS``; runs never depend on which
backend ran them.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import os
import socket
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path
from typing import Protocol

from mujoco_exp.config import OBJECTIVES, IRLConfig, validate
from toytree.bootstrapping import BOOTSTRAPS
from toytree.errors import UserError


def run_task(config: IRLConfig) -> str:
    """Run one task to completion; returns '' on success, else its one-line error."""
    from mujoco_exp.irl import run_irl

    try:
        run_irl(config, progress=False)
    except UserError as e:  # anything else is a bug: it propagates with its traceback
        return f"{config.out}: {e}"
    return ""


class Backend(Protocol):
    def run(self, tasks: list[IRLConfig], jobs: int) -> list[str]: ...


def _report(task: IRLConfig, error: str) -> None:
    status = "FAILED " + error if error else "done"
    print(f"[sweep] {task.out}: {status}", file=sys.stderr, flush=True)


class LocalBackend:
    """Processes on this machine (spawned, so each starts clean and sets one torch thread)."""

    def __init__(self, address: str = ""):
        if address:
            raise UserError("--address is for --backend ray")

    def run(self, tasks: list[IRLConfig], jobs: int) -> list[str]:
        errors = []
        with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(run_task, t): t for t in tasks}
            for done in as_completed(futures):
                error = done.result()
                _report(futures[done], error)
                if error:
                    errors.append(error)
        return errors


# An HTTP/2 client's first bytes: the connection preface, then an empty SETTINGS frame.
# Ray's GCS speaks gRPC, so over HTTP/2 it answers with a SETTINGS frame of its own (frame type
# 4 in the fourth byte of the 9-byte frame header); a service of another kind does not.
HTTP2_HELLO = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + b"\x00\x00\x00\x04\x00\x00\x00\x00\x00"
SETTINGS_FRAME = 4


def check_ray_address(address: str, timeout: float = 3.0) -> None:
    """Refuse, within 2 ``timeout`` seconds, a cluster address that does not answer as Ray:
    nothing listening, or a service that does not speak gRPC (``ray.init`` would retry for
    minutes, or hang, deaf to SIGTERM). ``ray://`` needs Ray Client (``ray[client]``, grpcio),
    which environment.txt does not install, and is refused unless grpcio is present. ``auto``
    is resolved by Ray itself."""
    if address in ("", "auto", "local"):
        return
    if address.startswith("ray://") and importlib.util.find_spec("grpc") is None:
        raise UserError(
            f"--address {address}: ray:// needs Ray Client (pip install 'ray[client]'), "
            "which environment.txt does not install; give the head's HOST:PORT (its GCS port, "
            "6379 unless set) or auto"
        )
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not host or not port.isdigit():
        raise UserError(f"--address {address!r}: use auto or HOST:PORT")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout) as sock:
            if address.startswith("ray://"):
                return  # Ray Client's own server: checked by ray.init
            sock.sendall(HTTP2_HELLO)
            answer = b""
            while len(answer) < 9:
                chunk = sock.recv(9 - len(answer))
                if not chunk:
                    break
                answer += chunk
    except OSError as e:
        reason = "no answer" if isinstance(e, TimeoutError) else e.strerror or str(e)
        raise UserError(f"no Ray cluster answers at {address} ({reason})") from None
    if len(answer) < 9 or answer[3] != SETTINGS_FRAME:
        raise UserError(
            f"the service at {address} does not answer as Ray (no gRPC handshake); "
            "give the head's HOST:PORT (its GCS port, 6379 unless set) or auto"
        )


class RayBackend:
    """One-CPU Ray tasks, at most ``jobs`` in flight; ``address`` '' starts a local Ray."""

    def __init__(self, address: str = ""):
        check_ray_address(address)
        self.address = address

    def run(self, tasks: list[IRLConfig], jobs: int) -> list[str]:
        import ray

        try:
            if self.address:
                ray.init(address=self.address, log_to_driver=False)
            else:
                ray.init(num_cpus=jobs, include_dashboard=False, log_to_driver=False)
        except ConnectionError as e:  # e.g. --address auto with no cluster running
            raise UserError(
                f"cannot connect to Ray at {self.address or 'a local Ray'}: {e}"
            ) from None
        try:
            remote = ray.remote(num_cpus=1)(run_task)
            pending, errors = {}, []
            queue = list(tasks)
            while queue or pending:
                while queue and len(pending) < jobs:
                    task = queue.pop(0)
                    pending[remote.remote(task)] = task
                done, _ = ray.wait(list(pending), num_returns=1)
                task = pending.pop(done[0])
                error = ray.get(done[0])
                _report(task, error)
                if error:
                    errors.append(error)
            return errors
        finally:
            ray.shutdown()


BACKENDS: dict[str, type] = {"local": LocalBackend, "ray": RayBackend}


def parse_methods(text: str) -> list[tuple[str, str]]:
    """'maxentirl:none,maxentirl:erb+eqb' -> [(objective, bootstrap), ...]."""
    methods = []
    for item in text.split(","):
        objective, _, bootstrap = item.strip().partition(":")
        if objective not in OBJECTIVES or bootstrap not in BOOTSTRAPS:
            raise UserError(
                f"bad method {item!r}: use OBJECTIVE:BOOTSTRAP with objective in "
                f"{OBJECTIVES} and bootstrap in {BOOTSTRAPS}"
            )
        methods.append((objective, bootstrap))
    return methods


def make_tasks(
    base: IRLConfig,
    envs: list[str],
    methods: list[tuple[str, str]],
    seeds: list[int],
    demos: str,
    out: str,
) -> list[IRLConfig]:
    """One config per env x method x seed, writing ``OUT/ENV-OBJECTIVE/BOOTSTRAP/seedSEED`` (the
    layout of every study folder under ``results/mujoco``: ``ENV-STUDY/VARIANT/seedSEED``);
    ``demos`` may contain ``{env}``. A grid that names a run twice (``--seeds 0,0``) is refused:
    two processes would write one folder."""
    tasks = []
    for env in envs:
        for objective, bootstrap in methods:
            for seed in seeds:
                folder = Path(out) / f"{env}-{objective}" / bootstrap / f"seed{seed}"
                task = dataclasses.replace(
                    base,
                    env=env,
                    objective=objective,
                    bootstrap=bootstrap,
                    seed=seed,
                    demos=demos.format(env=env),
                    out=str(folder),
                )
                validate(task)
                if any(t.out == task.out for t in tasks):
                    raise UserError(
                        f"the sweep names the run {folder} twice (env {env}, method "
                        f"{objective}:{bootstrap}, seed {seed}); list each once"
                    )
                tasks.append(task)
    return tasks


def check_demos_fit(tasks: list[IRLConfig]) -> None:
    """Load every task's demos against its env once, before any run starts: a file that does
    not fit the second env is refused now, not after the first env's runs have trained."""
    from mujoco_exp.demos import load_demos

    for key in sorted({(t.demos, t.env, t.expert_episodes) for t in tasks}):
        load_demos(*key)


def sweep(
    tasks: list[IRLConfig], backend: str = "local", jobs: int = 0, address: str = ""
) -> list[str]:
    """Run every task with the named backend; returns the failed tasks' one-line errors."""
    if backend not in BACKENDS:
        raise UserError(f"unknown backend {backend!r}; choose from {sorted(BACKENDS)}")
    runner = BACKENDS[backend](address)  # an address that is not Ray's is refused first
    check_demos_fit(tasks)
    return runner.run(tasks, jobs or os.cpu_count() or 1)
