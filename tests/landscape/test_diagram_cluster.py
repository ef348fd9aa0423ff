"""`landscape diagram --scheduler`: the cells as chunked jobs on a Dask cluster, same files."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from landscape.cli import main
from reduced.run.engine import INSTALL_HINT

ARGS = ["diagram", "--amplitudes", "pi/6,pi/3", "--xis", "0,0.5,1", "--trials", "2"]
ARGS += ["--steps-per-cycle", "48"]


def test_diagram_on_a_cluster_writes_the_local_csv(cluster: str, tmp_path: Path) -> None:
    """Both reference legs through the scheduler give byte for byte the in-process diagram.csv."""
    assert main([*ARGS, "--out", str(tmp_path / "local")]) == 0
    assert main([*ARGS, "--scheduler", cluster, "--out", str(tmp_path / "dask")]) == 0
    local = (tmp_path / "local" / "diagram.csv").read_text()
    assert (tmp_path / "dask" / "diagram.csv").read_text() == local
    assert len(local.splitlines()) == 1 + 2 * 2 * 3 * 2


def test_missing_distributed_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """--scheduler without dask.distributed installed: exit 2, the install hint on one line of
    stderr, nothing written."""
    monkeypatch.setitem(sys.modules, "distributed", None)
    out = tmp_path / "never"
    assert main([*ARGS, "--scheduler", "tcp://127.0.0.1:8786", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and INSTALL_HINT in err
    assert not out.exists()
