"""``python -m coursekit``: the student edition, the slides and the handouts.

    python -m coursekit student-edition --out DIR [--book]   # notebooks without solutions, a book
    python -m coursekit slides [--build-only DIR] [NOTEBOOK]   # the lecture notebooks as slides
    python -m coursekit handout --out DIR [--only NAME] [--no-book | --book-source BOOK]

User errors (a bad folder, an unmarked solution, no Chromium) are one line on stderr with exit
status 2, as in ``toytree`` and ``mujoco_exp``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from coursekit import BOOK_DIR, LECTURE_NOTEBOOKS, NOTEBOOKS
from toytree.configcli import run_command


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="coursekit", description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)

    student = commands.add_parser(
        "student-edition",
        help="the notebooks without their solutions (hints kept, outputs cleared) and a book "
        "that builds from them",
    )
    student.add_argument("--out", type=Path, required=True, help="a new or empty folder")
    student.add_argument(
        "--book",
        action="store_true",
        help="also build its book (jupyter-book build DIR/book --warningiserror)",
    )
    student.set_defaults(func=command_student_edition)

    slides = commands.add_parser(
        "slides", help="serve the lecture notebooks as reveal.js slides with Voila (offline)"
    )
    slides.add_argument(
        "notebook", nargs="?", choices=LECTURE_NOTEBOOKS, help="serve only this notebook"
    )
    slides.add_argument("--port", type=int, default=8866)
    slides.add_argument(
        "--build-only",
        type=Path,
        metavar="DIR",
        help="write the slide notebooks into DIR and print the command that serves them",
    )
    slides.set_defaults(func=command_slides)

    handout = commands.add_parser(
        "handout", help="a two-page PDF per lecture notebook and a PDF of the whole book"
    )
    handout.add_argument("--out", type=Path, required=True, help="the folder for the PDFs")
    handout.add_argument(
        "--only", action="append", choices=NOTEBOOKS, help="this notebook only (repeatable)"
    )
    book = handout.add_mutually_exclusive_group()
    book.add_argument("--no-book", action="store_true", help="skip the whole book's PDF")
    book.add_argument(
        "--book-source",
        type=Path,
        default=BOOK_DIR,
        metavar="BOOK",
        help="the book to print (default: book; a student edition's is DIR/book)",
    )
    handout.set_defaults(func=command_handout)
    return parser


def command_student_edition(args: argparse.Namespace) -> None:
    from coursekit import student

    start = time.perf_counter()
    removed = student.build(args.out)
    solutions = sum(len(r.solutions) for r in removed.values())
    hints = sum(r.hints for r in removed.values())
    print(
        f"student edition in {args.out}: {len(removed)} notebooks, {solutions} solutions "
        f"removed, {hints} hints kept, outputs cleared ({time.perf_counter() - start:.1f} s)"
    )
    if not args.book:
        print(f"its book: jupyter-book build {args.out / 'book'}")
        return
    from coursekit import book

    start = time.perf_counter()
    index = book.build(args.out / "book", args.out / "book")
    print(f"its book: {index} ({time.perf_counter() - start:.1f} s)")


def command_slides(args: argparse.Namespace) -> None:
    from coursekit import slides

    names = (args.notebook,) if args.notebook else LECTURE_NOTEBOOKS
    if args.build_only:
        command = slides.build(args.build_only, names, args.port)
        print(f"slides in {args.build_only}; serve them with:\n  {' '.join(command)}")
    else:
        slides.serve(names, args.port)


def command_handout(args: argparse.Namespace) -> None:
    from coursekit import handout

    names = tuple(args.only) if args.only else LECTURE_NOTEBOOKS
    book_dir = None if args.no_book else args.book_source
    for path, pages, seconds in handout.build(args.out, names, book_dir):
        print(f"{path}: {pages} pages, {path.stat().st_size / 1024:.0f} KiB, {seconds:.1f} s")


def main(argv: list[str] | None = None) -> int:
    return run_command("coursekit", build_parser(), argv)
