"""The course's curve cache on disk: a notebook opened again reads what an earlier run computed,
computes only what is missing, and never reads an entry made by other code or settings."""

from __future__ import annotations

import numpy as np
import pytest

from toytree import ToyConfig, course_curves, learning_curves

CONFIG = ToyConfig(iterations=6)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(course_curves.CACHE_ENV, str(tmp_path))
    course_curves.curves.cache_clear()
    yield tmp_path
    course_curves.curves.cache_clear()


def test_a_computed_entry_is_written_and_read_back_by_the_next_run(cache):
    computed = course_curves.curves(CONFIG, "erb", 2)
    np.testing.assert_array_equal(computed, learning_curves(CONFIG, "erb", range(2)))
    assert [p.name for p in cache.iterdir()] == [course_curves.cache_path(CONFIG, "erb", 2).name]
    # the next run (an empty memory cache) reads the entry: a planted value comes back
    planted = np.full_like(computed, 1.2345)
    np.save(course_curves.cache_path(CONFIG, "erb", 2), planted)
    course_curves.curves.cache_clear()
    np.testing.assert_array_equal(course_curves.curves(CONFIG, "erb", 2), planted)
    assert not course_curves.curves(CONFIG, "erb", 2).flags.writeable


def test_other_settings_and_unreadable_entries_are_computed(cache):
    paths = {
        course_curves.cache_path(CONFIG, "erb", 2),
        course_curves.cache_path(CONFIG, "erb", 3),
        course_curves.cache_path(CONFIG, "erb+eqb", 2),
        course_curves.cache_path(CONFIG.with_(policy_lr=1e-2), "erb", 2),
    }
    assert len(paths) == 4
    entry = course_curves.cache_path(CONFIG, "erb", 2)
    entry.write_bytes(b"cut short by a kill")
    np.testing.assert_array_equal(
        course_curves.curves(CONFIG, "erb", 2), learning_curves(CONFIG, "erb", range(2))
    )
    assert np.load(entry).shape == (2, CONFIG.iterations + 1)


def test_the_key_follows_the_learning_code_not_the_drawing_code(cache, monkeypatch):
    before = course_curves.cache_path(CONFIG, "erb", 2)
    monkeypatch.setattr(course_curves, "code_fingerprint", lambda: "edited learner")
    assert course_curves.cache_path(CONFIG, "erb", 2) != before
    assert {"plots.py", "style.py", "course.py"} <= course_curves.NOT_LEARNING
    assert "learner.py" not in course_curves.NOT_LEARNING
