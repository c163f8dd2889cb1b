"""Inputs a hostile user gives (issue 34) where they enter: the tree env's actions and order of
calls, and a Ray address that is not Ray's."""

from __future__ import annotations

import socket
import threading
from collections.abc import Iterator

import numpy as np
import pytest
from gymnasium.error import InvalidAction, ResetNeeded

from mujoco_exp.sweep import check_ray_address
from tests.helpers.tiny_runs import ENV, assert_one_error_line, run
from toytree.errors import UserError
from toytree.gym_env import TreeEnv


def test_the_tree_env_refuses_a_step_before_reset():
    env = TreeEnv(branching=3, depth=2)
    with pytest.raises(ResetNeeded, match="call reset"):
        env.step(0)


@pytest.mark.parametrize("action", [1.7, 1.0, True, -1, 3, np.array(1.0), "1", np.array([1])])
def test_the_tree_env_refuses_actions_outside_its_space(action):
    env = TreeEnv(branching=3, depth=2)
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match=r"is not in Discrete\(3\)"):
        env.step(action)
    assert env.tree._node == 0 and env.tree._t == 0  # nothing moved


def test_the_tree_env_takes_integer_actions_of_every_kind():
    env = TreeEnv(branching=3, depth=2)
    env.reset(seed=0)
    assert env.step(np.int64(1))[0] == 2  # child of the root by action a: 1 + a
    assert env.step(np.array(2))[0] == 3 * 2 + 1 + 2


@pytest.fixture
def listener(request) -> Iterator[int]:
    """A local TCP service that is not Ray: it greets as SSH does, or says nothing."""
    server = socket.create_server(("127.0.0.1", 0))
    greeting = request.param

    def serve() -> None:
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            if greeting:
                conn.sendall(greeting)

    threading.Thread(target=serve, daemon=True).start()
    yield server.getsockname()[1]
    server.close()


@pytest.mark.parametrize(
    ("listener", "needle"),
    [
        (b"SSH-2.0-OpenSSH_9.6\r\n", "does not answer as Ray (no gRPC handshake)"),
        (b"", "(no answer)"),
    ],
    indirect=["listener"],
)
def test_a_service_that_is_not_ray_is_refused_within_10_s(listener, needle, tmp_path):
    argv = ["sweep", "--backend", "ray", "--address", f"127.0.0.1:{listener}", "--envs", ENV]
    done, seconds = run([*argv, "--out", str(tmp_path / "s")])
    assert_one_error_line(done, needle)
    assert seconds < 10 + 5  # the check's own 10 s, and the start of a Python process
    assert not (tmp_path / "s").exists()


def test_ray_client_addresses_are_refused_while_the_environment_lacks_ray_client():
    pytest.importorskip("ray")
    try:
        import grpc  # noqa: F401

        pytest.skip("grpcio is installed here: ray:// addresses are left to Ray Client")
    except ImportError:
        pass
    with pytest.raises(UserError, match=r"ray:// needs Ray Client \(pip install 'ray\[client\]'\)"):
        check_ray_address("ray://127.0.0.1:10001")


def test_sweep_help_names_only_address_forms_that_work():
    done, _ = run(["sweep", "--help"])
    assert done.returncode == 0
    assert "ray://" not in done.stdout
    assert "auto or the head's HOST:PORT" in " ".join(done.stdout.split())
