"""Tests of ``mujoco_exp``: one file per module where a module has its own, and its CLI."""
