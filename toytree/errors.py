"""The errors a user can cause, shared by ``toytree`` and ``mujoco_exp``.

Both command lines print a ``UserError`` as one line on stderr and exit with code 2; every
other exception is a bug and keeps its traceback. Raise ``UserError`` only where the cause is
outside the code: a flag, a file, a folder, a cluster address, or a run stopped for a reason
its message states.
"""

from __future__ import annotations


class UserError(Exception):
    """A bad input, or a run stopped for a stated reason: one line on stderr, exit code 2."""


class ConfigError(UserError, ValueError):
    """A configuration value out of range. It is also a ``ValueError``, so Python code that
    builds configs (notebooks, tests) can catch it the way it catches any bad argument."""
