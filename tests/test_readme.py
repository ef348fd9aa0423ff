"""The README's table of commands: every line parses, and run top to bottom they all work."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
ROW = re.compile(r"^\| [^|]+ \| `([^`]+)` \| \d+ \|$")


def table_commands() -> list[list[str]]:
    """The commands of the README's "What you can do" table, in order, as argv lists."""
    return [shlex.split(m[1]) for line in README.read_text().splitlines() if (m := ROW.match(line))]


def _parser(argv: list[str]) -> tuple[object, list[str]]:
    """The argument parser of a table command and the arguments it gets."""
    from landscape.cli import get_argument_parser as landscape_parser
    from optimize.cli import get_argument_parser as optimal_gait_parser
    from reduced.cli.parser import get_argument_parser as reduced_parser
    from righting.cli import get_argument_parser as righting_parser
    from validation.cli import get_argument_parser as validate_parser

    if argv[:3] == ["python", "-m", "reduced"]:
        return reduced_parser(), argv[3:]
    parsers = {
        "landscape": landscape_parser,
        "validate": validate_parser,
        "optimal-gait": optimal_gait_parser,
        "righting": righting_parser,
    }
    return parsers[argv[0]](), argv[1:]


def test_the_table_lists_every_command() -> None:
    """The table holds a line for each console script and for ``python -m reduced``."""
    heads = {" ".join(argv[:3]) if argv[0] == "python" else argv[0] for argv in table_commands()}
    assert heads == {"python -m reduced", "landscape", "validate", "optimal-gait", "righting"}
    assert len(table_commands()) >= 10


@pytest.mark.parametrize("argv", table_commands(), ids=lambda argv: " ".join(argv[:4]))
def test_every_table_command_parses(argv: list[str]) -> None:
    """Each command of the table is accepted by its parser exactly as written."""
    parser, args = _parser(argv)
    parsed = parser.parse_args(args)
    assert callable(parsed.func)


@pytest.mark.slow
def test_the_table_runs_top_to_bottom(tmp_path: Path) -> None:
    """On a fresh folder every command of the table, in order and exactly as written, exits 0
    and leaves the files the next ones read (about 10 minutes on 2 cores)."""
    bin_dir = Path(sys.executable).parent
    for argv in table_commands():
        exe = [sys.executable] if argv[0] == "python" else [str(bin_dir / argv[0])]
        proc = subprocess.run(
            exe + argv[1:], cwd=tmp_path, capture_output=True, text=True, timeout=1800
        )
        assert proc.returncode == 0, (argv, proc.stderr[-2000:])
    for made in (
        "selfright.urdf",
        "landscape-compute-out/summary.json",
        "landscape-diagram-out/diagram.csv",
        "landscape-design-chart-out/design_chart.csv",
        "run.gif",
        "validate-sweep-out/diagram.csv",
        "validate-sweep-out/agreement.json",
        "validate-sweep-out/efficiency_leg11cm.png",
        "validate-robustness-out/robustness_torque.csv",
        "validate-sweep-out/recommended_leg11cm.json",
        "landscape-robustness-out/robustness_torque.csv",
        "optimal-gait-out/gait.json",
    ):
        assert (tmp_path / made).exists(), made
