"""An optional extra that is not installed is one line naming what to install, for every
command that can use it."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from landscape.cli import main as landscape_main
from reduced.run.engine import INSTALL_HINT
from validation.cli import main as validate_main

DIAGRAM = "diagram --amplitudes pi/6,pi/3 --xis 0,0.5,1 --trials 2 --steps-per-cycle 48"
SWEEP = "sweep --leg 0 --amplitudes pi/4,pi/3 --xis 0,1 --trials 2 --cycles 1 --quiet"


@pytest.mark.parametrize(
    ("main", "argv"),
    [(landscape_main, DIAGRAM.split()), (validate_main, SWEEP.split())],
    ids=["landscape diagram", "validate sweep"],
)
def test_scheduler_without_distributed_is_one_line_and_exit_2(
    main: Callable[[list[str]], int],
    argv: list[str],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """--scheduler without dask.distributed installed: exit 2, the install hint on one line of
    stderr, nothing written."""
    monkeypatch.setitem(sys.modules, "distributed", None)
    out = tmp_path / "never"
    assert main([*argv, "--scheduler", "tcp://127.0.0.1:8786", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and INSTALL_HINT in err
    assert not out.exists()
