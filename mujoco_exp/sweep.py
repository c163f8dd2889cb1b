"""``sweep``: env x method x seed IRL runs, each its own resumable run folder.

The grid becomes a list of ``IRLConfig`` tasks; a *backend* runs them. ``local`` runs them in
separate processes on this machine, one torch thread each, at most ``jobs`` at a time (default:
the core count). A backend is any object with ``run(tasks, jobs) -> list[str]`` registered in
``BACKENDS``; runs themselves never depend on which backend ran them.
"""

from __future__ import annotations

import dataclasses
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path
from typing import Protocol

from mujoco_exp.config import BOOTSTRAPS, OBJECTIVES, IRLConfig, validate
from mujoco_exp.runs import UserError


def run_task(config: IRLConfig) -> str:
    """Run one task to completion; returns '' on success, else its one-line error."""
    from mujoco_exp.irl import run_irl

    try:
        run_irl(config, progress=False)
    except (UserError, ValueError) as e:
        return f"{config.out}: {e}"
    return ""


class Backend(Protocol):
    def run(self, tasks: list[IRLConfig], jobs: int) -> list[str]: ...


class LocalBackend:
    """Processes on this machine (spawned, so each starts clean and sets one torch thread)."""

    def run(self, tasks: list[IRLConfig], jobs: int) -> list[str]:
        errors = []
        with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(run_task, t): t for t in tasks}
            for done in as_completed(futures):
                error = done.result()
                status = "FAILED " + error if error else "done"
                print(f"[sweep] {futures[done].out}: {status}", file=sys.stderr, flush=True)
                if error:
                    errors.append(error)
        return errors


BACKENDS: dict[str, type] = {"local": LocalBackend}


def parse_methods(text: str) -> list[tuple[str, str]]:
    """'maxentirl:none,maxentirl:erb+eqb' -> [(objective, bootstrap), ...]."""
    methods = []
    for item in text.split(","):
        objective, _, bootstrap = item.strip().partition(":")
        if objective not in OBJECTIVES or bootstrap not in BOOTSTRAPS:
            raise UserError(f"bad method {item!r}: use OBJECTIVE:BOOTSTRAP with objective in "
                            f"{OBJECTIVES} and bootstrap in {BOOTSTRAPS}")
        methods.append((objective, bootstrap))
    return methods


def make_tasks(base: IRLConfig, envs: list[str], methods: list[tuple[str, str]],
               seeds: list[int], demos: str, out: str) -> list[IRLConfig]:
    """One config per env x method x seed; ``demos`` may contain ``{env}``."""
    tasks = []
    for env in envs:
        for objective, bootstrap in methods:
            for seed in seeds:
                folder = Path(out) / env / f"{objective}_{bootstrap}" / f"seed{seed}"
                task = dataclasses.replace(base, env=env, objective=objective,
                                           bootstrap=bootstrap, seed=seed,
                                           demos=demos.format(env=env), out=str(folder))
                validate(task)
                tasks.append(task)
    return tasks


def sweep(tasks: list[IRLConfig], backend: str = "local", jobs: int = 0) -> list[str]:
    if backend not in BACKENDS:
        raise UserError(f"unknown backend {backend!r}; choose from {sorted(BACKENDS)}")
    return BACKENDS[backend]().run(tasks, jobs or os.cpu_count() or 1)
