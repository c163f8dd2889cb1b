"""``sweep``: env x method x seed IRL runs, each its own resumable run folder.

The grid becomes a list of ``IRLConfig`` tasks; a *backend* runs them. ``local`` runs them in
separate processes on this machine, one torch thread each, at most ``jobs`` at a time (default:
the core count). ``ray`` runs each as a one-CPU Ray task: on an existing cluster with
``--address auto`` (or ``ray://HOST:10001``), else on a local Ray started with this machine's
cores; run folders are written by the workers, so on a cluster ``--out`` must be a path every
node sees (a shared filesystem). A backend is any class taking ``address`` with
``run(tasks, jobs) -> list[str]``, registered in ``BACKENDS``; runs never depend on which
backend ran them.
"""

from __future__ import annotations

import dataclasses
import os
import socket
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path
from typing import Protocol

from mujoco_exp.config import BOOTSTRAPS, OBJECTIVES, IRLConfig, validate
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


def check_ray_address(address: str, timeout: float = 3.0) -> None:
    """Refuse a cluster address nothing answers at, within ``timeout`` seconds: ``ray.init``
    would otherwise retry for minutes. ``auto`` is resolved by Ray itself."""
    if address in ("", "auto", "local"):
        return
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not host or not port.isdigit():
        raise UserError(f"--address {address!r}: use auto, HOST:PORT or ray://HOST:PORT")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as e:
        reason = "no answer" if isinstance(e, TimeoutError) else e.strerror or str(e)
        raise UserError(f"no Ray cluster answers at {address} ({reason})") from None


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
    """One config per env x method x seed; ``demos`` may contain ``{env}``."""
    tasks = []
    for env in envs:
        for objective, bootstrap in methods:
            for seed in seeds:
                folder = Path(out) / env / f"{objective}_{bootstrap}" / f"seed{seed}"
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
                tasks.append(task)
    return tasks


def sweep(
    tasks: list[IRLConfig], backend: str = "local", jobs: int = 0, address: str = ""
) -> list[str]:
    """Run every task with the named backend; returns the failed tasks' one-line errors."""
    if backend not in BACKENDS:
        raise UserError(f"unknown backend {backend!r}; choose from {sorted(BACKENDS)}")
    return BACKENDS[backend](address).run(tasks, jobs or os.cpu_count() or 1)
