"""``toytree.configcli``: dataclass fields as options (both documentation styles), and the one
error policy of both command lines: bad input is one line and exit code 2, a bug a traceback."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import pytest

from toytree.configcli import (
    Parser,
    add_config_options,
    comma_separated,
    config_from_args,
    field_help,
    run_cli,
)
from toytree.errors import ConfigError, UserError


@dataclass(frozen=True)
class Documented:
    """Attribute docstrings, as ``ToyConfig``."""

    rate: float = 0.1
    """Step size of Eq. 12. More text here is not part of the help."""
    limit: int | None = None
    """Open. A cap; None means none."""
    sizes: tuple[int, ...] = (1, 2)
    """Sizes to try."""
    pair: tuple[float, float] = (0.0, 1.0)
    """Low and high."""
    flag: bool = False
    """Switch it on."""
    mode: str = field(default="a", metadata={"choices": ("a", "b")})
    """Which mode."""

    def __post_init__(self) -> None:
        if self.rate < 0:
            raise ConfigError(f"rate must be >= 0, got {self.rate}")


@dataclass
class Base:
    name: str = field(default="x", metadata={"help": "the name"})


@dataclass
class WithHelp(Base):
    """``metadata={"help": ...}``, as mujoco_exp's configs, inherited fields included."""

    on: bool = field(default=True, metadata={"help": "on or off"})


def parse(cls: type, *argv: str):
    parser = Parser(prog="test")
    add_config_options(parser, cls)
    return config_from_args(parser.parse_args(list(argv)), cls)


def test_types_defaults_and_both_boolean_forms():
    assert parse(Documented) == Documented()
    got = parse(
        Documented,
        "--rate",
        "0.5",
        "--limit",
        "3",
        "--sizes",
        "4",
        "5",
        "6",
        "--pair",
        "-1",
        "2",
        "--flag",
        "--mode",
        "b",
    )
    assert got == Documented(0.5, 3, (4, 5, 6), (-1.0, 2.0), True, "b")
    assert parse(Documented, "--flag", "--no-flag").flag is False
    assert parse(Documented, "--limit", "none").limit is None
    assert parse(WithHelp, "--no-on", "--name", "y") == WithHelp(name="y", on=False)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--rate", "nan"], "argument --rate: must be a finite number, got 'nan'"),
        (["--rate=-inf"], "argument --rate: must be a finite number, got '-inf'"),
        (["--rate", "fast"], "argument --rate: invalid float value: 'fast'"),
        (["--limit", "2.5"], "argument --limit: invalid int value: '2.5'"),
        (["--mode", "c"], "argument --mode: invalid choice: 'c'"),
        (["--pair", "1"], "argument --pair: expected 2 arguments"),
        (["--rate", "-1"], "rate must be >= 0, got -1.0"),
    ],
)
def test_bad_values_are_user_errors(argv, message):
    with pytest.raises(UserError) as error:
        parse(Documented, *argv)
    assert str(error.value).startswith(message)


def test_help_from_either_documentation_style():
    assert field_help(Documented) == {
        "rate": "Step size of Eq. 12",
        "limit": "(open) A cap; None means none.",
        "sizes": "Sizes to try.",
        "pair": "Low and high.",
        "flag": "Switch it on.",
        "mode": "Which mode.",
    }
    assert field_help(WithHelp) == {"name": "the name", "on": "on or off"}
    parser = Parser(prog="test")
    add_config_options(parser, Documented)
    text = parser.format_help()
    assert "--flag, --no-flag" in text and "(default: 1 2)" in text and "{a,b}" in text


def test_comma_separated():
    assert comma_separated(int, "integers")("0, 1,2") == [0, 1, 2]
    parser = Parser(prog="test")
    parser.add_argument("--seeds", type=comma_separated(int, "integers"))
    with pytest.raises(UserError, match="expected comma-separated integers, got 'a,b'"):
        parser.parse_args(["--seeds", "a,b"])


def test_error_policy(capsys):
    def bad_input() -> None:
        raise UserError("first line\n  second line")

    assert run_cli("prog", bad_input) == 2
    assert capsys.readouterr().err == "prog: error: first line second line\n"
    assert run_cli("prog", lambda: None) == 0

    def bug() -> None:
        raise ValueError("a bug of ours")

    with pytest.raises(ValueError, match="a bug of ours"):  # not turned into one line
        run_cli("prog", bug)


def test_config_errors_are_value_errors_too():
    with pytest.raises(ValueError):
        Documented(rate=-1.0)
    assert issubclass(ConfigError, UserError)
    assert dataclasses.is_dataclass(Documented)
