"""Tests of the course: notebooks, their narration and "Try this" cells, book, browser."""
