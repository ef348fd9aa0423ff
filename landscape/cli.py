"""``landscape``: quasi-static landscapes (``compute``) and behaviour diagrams (``diagram``)."""

from __future__ import annotations

import argparse

from reduced.cli import OneLineParser, run_main


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``landscape`` argument parser."""
    parser = OneLineParser(
        prog="landscape",
        description="Quasi-static energy landscapes, barriers and predicted self-righting "
        "behaviour diagrams. Energies in [J], lengths [m] (--leg in cm), angles [rad].",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    _add_compute(sub)
    _add_diagram(sub)
    return parser


# ---- landscape compute --------------------------------------------------------------------------
def _add_compute(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("compute", help="landscape, rest states and barriers of one robot")


# ---- landscape diagram --------------------------------------------------------------------------
def _add_diagram(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("diagram", help="quasi-static predicted behaviour diagram")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``landscape`` console script."""
    return run_main(get_argument_parser(), argv)
