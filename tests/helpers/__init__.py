"""Helpers shared by several test files (not tests: no ``test_`` prefix)."""
