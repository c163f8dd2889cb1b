"""Documented dataclasses as command-line options, and the error policy of both command lines.

``python -m toytree`` and ``python -m mujoco_exp`` both build their options here, so the config
dataclasses stay the one source of truth: every field becomes ``--field-name`` with its help
text, its type and its default. A field is documented either by ``metadata={"help": ...}`` or
by a docstring right below it (the attribute-docstring style of ``ToyConfig``; the first
sentence is the help, and a leading "Open." becomes "(open)"). ``metadata={"choices": ...}``
restricts a field to those values.

Types: ``bool`` gives ``--flag`` and ``--no-flag``; ``int``, ``float`` (finite numbers only)
and ``str``; ``X | None`` also accepts ``none``; ``tuple[X, ...]`` takes one or more values,
``tuple[X, Y]`` exactly two.

Errors (``run_cli``): a ``UserError`` (a bad flag or value included) prints one line on stderr
and exits with code 2; any other exception is a bug and shows its normal traceback.

Why not ``tyro`` (1.0.16, tried for issue 33): it reads the same docstrings and refuses NaN
through the configs' own checks, but prints every error as a boxed block of 5 to 14 lines;
``console_outputs=False`` prints nothing for an unknown flag and still the box for a bad
value, and only its private ``tyro._errors`` hook could make them one line.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import inspect
import math
import os
import re
import sys
import textwrap
import types
import typing
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from toytree.errors import UserError


class Parser(argparse.ArgumentParser):
    """argparse, with its errors raised as ``UserError`` (one line) instead of printed with the
    usage block and a ``SystemExit``."""

    def error(self, message: str) -> typing.NoReturn:
        raise UserError(message)


def run_cli(prog: str, main: Callable[[], None], interrupted: str = "interrupted") -> int:
    """Run ``main`` under the error policy; returns the process exit code (0, 2 for a
    ``UserError``, 130 with the line ``interrupted`` after Ctrl-C, 1 and no traceback when the
    reader of stdout has gone, as ``| head`` does)."""
    try:
        main()
    except UserError as error:
        # Messages may embed a library's multi-line text; the policy is one line.
        print(f"{prog}: error: {' '.join(str(error).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: {interrupted}", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader left (``| head``): not an error of ours. Python's documented recipe points
        # stdout at devnull, so that the flush at exit does not raise again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except SystemExit as done:  # --help prints and exits 0 through argparse
        return done.code if isinstance(done.code, int) else 0
    return 0


def run_command(
    prog: str,
    parser: argparse.ArgumentParser,
    argv: list[str] | None,
    interrupted: str = "interrupted",
) -> int:
    """Parse ``argv`` and run its subcommand (each subparser's ``set_defaults(func=...)``, called
    with the parsed arguments) under ``run_cli``'s error policy; returns the exit code."""

    def run() -> None:
        args = parser.parse_args(argv)
        args.func(args)

    return run_cli(prog, run, interrupted)


def finite_float(text: str) -> float:
    """argparse type: a float that is neither NaN nor infinite."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def comma_separated(convert: Callable[[str], Any], what: str) -> Callable[[str], list]:
    """argparse type: ``a,b,c`` converted item by item, e.g. a list of seeds."""

    def parse(text: str) -> list:
        try:
            return [convert(item.strip()) for item in text.split(",")]
        except (ValueError, argparse.ArgumentTypeError):
            raise argparse.ArgumentTypeError(
                f"expected comma-separated {what}, got {text!r}"
            ) from None

    return parse


def _optional(convert: Callable[[str], Any]) -> Callable[[str], Any]:
    def parse(text: str) -> Any:
        return None if text.lower() == "none" else convert(text)

    parse.__name__ = getattr(convert, "__name__", "value")  # argparse names it in errors
    return parse


def _converter(hint: Any) -> Callable[[str], Any]:
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        inner = [a for a in typing.get_args(hint) if a is not type(None)]
        if len(inner) != 1:
            raise TypeError(f"unsupported union type {hint}")
        convert = _converter(inner[0])
        return _optional(convert) if type(None) in typing.get_args(hint) else convert
    if hint is float:
        return finite_float
    if hint in (int, str):
        return hint
    raise TypeError(f"unsupported field type {hint}")


def _first_sentence(doc: str) -> str:
    text = re.sub(r"^Open\.\s*", "(open) ", " ".join(doc.split()))
    # "Eq. 12" is no sentence end; a sentence starts with a capital, "(" or "`".
    return re.split(r"(?<!Eq)\.\s+(?=[A-Z(`])", text)[0]


@functools.cache
def _attribute_docs(cls: type) -> dict[str, str]:
    found: dict[str, str] = {}
    for klass in reversed(cls.__mro__):  # a subclass's docstring wins over its base's
        if not dataclasses.is_dataclass(klass):
            continue
        try:
            body = ast.parse(textwrap.dedent(inspect.getsource(klass))).body[0].body
        except (OSError, TypeError):  # no source (built interactively): no docstrings
            continue
        for node, doc in zip(body, body[1:], strict=False):
            if (
                isinstance(node, ast.AnnAssign)
                and isinstance(node.target, ast.Name)
                and isinstance(doc, ast.Expr)
                and isinstance(doc.value, ast.Constant)
                and isinstance(doc.value.value, str)
            ):
                found[node.target.id] = _first_sentence(doc.value.value)
    return found


def field_help(cls: type) -> dict[str, str]:
    """Each field's help text: ``metadata["help"]``, else its attribute docstring."""
    docs = _attribute_docs(cls)
    return {f.name: f.metadata.get("help", docs.get(f.name, "")) for f in dataclasses.fields(cls)}


def flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def add_config_options(
    parser: argparse.ArgumentParser,
    cls: type,
    exclude: Iterable[str] = (),
    title: str | None = None,
) -> None:
    """One option per field of the dataclass ``cls`` (but ``exclude``). Only the options given
    end up in the parsed namespace, so ``config_from_args`` can layer them over other values."""
    target: Any = parser.add_argument_group(title) if title else parser
    hints = typing.get_type_hints(cls)
    helps = field_help(cls)
    for f in dataclasses.fields(cls):
        if f.name in exclude:
            continue
        hint = hints[f.name]
        default = f.default if f.default is not dataclasses.MISSING else None
        shown = " ".join(map(str, default)) if isinstance(default, tuple) else default
        options: dict[str, Any] = {
            "dest": f.name,
            "default": argparse.SUPPRESS,
            "help": f"{helps[f.name]} (default: {shown})".replace("%", "%%"),
        }
        if hint is bool:
            options["action"] = argparse.BooleanOptionalAction
        elif typing.get_origin(hint) is tuple:
            args = typing.get_args(hint)
            if len(args) == 2 and args[1] is Ellipsis:
                options.update(type=_converter(args[0]), nargs="+")
            elif len(set(args)) == 1:
                options.update(type=_converter(args[0]), nargs=len(args))
            else:
                raise TypeError(f"unsupported tuple type {hint} of {cls.__name__}.{f.name}")
        else:
            options["type"] = _converter(hint)
        if "choices" in f.metadata:
            options["choices"] = f.metadata["choices"]
        target.add_argument(flag(f.name), **options)


def given_options(
    args: argparse.Namespace, cls: type, exclude: Iterable[str] = ()
) -> dict[str, Any]:
    """The fields of ``cls`` set on the command line (lists turned into tuples)."""
    given = {}
    for f in dataclasses.fields(cls):
        if f.name in exclude or not hasattr(args, f.name):
            continue
        value = getattr(args, f.name)
        given[f.name] = tuple(value) if isinstance(value, list) else value
    return given


def config_from_args(
    args: argparse.Namespace,
    cls: type,
    base: Mapping[str, Any] | None = None,
    exclude: Iterable[str] = (),
) -> Any:
    """``cls`` built from ``base`` overridden by the options given; the rest keep their
    defaults. Out-of-range values raise the config's own error (a ``UserError``)."""
    return cls(**{**(base or {}), **given_options(args, cls, exclude)})
