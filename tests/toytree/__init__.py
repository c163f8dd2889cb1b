"""Tests of ``toytree``, one file per module where a module has its own."""
