"""`landscape diagram --scheduler`: the cells as chunked jobs on a Dask cluster, same files."""

from __future__ import annotations

from pathlib import Path

from landscape.cli import main

ARGS = ["diagram", "--amplitudes", "pi/6,pi/3", "--xis", "0,0.5,1", "--trials", "2"]
ARGS += ["--steps-per-cycle", "48"]


def test_diagram_on_a_cluster_writes_the_local_csv(cluster: str, tmp_path: Path) -> None:
    """Both reference legs through the scheduler give byte for byte the in-process diagram.csv."""
    assert main([*ARGS, "--out", str(tmp_path / "local")]) == 0
    assert main([*ARGS, "--scheduler", cluster, "--out", str(tmp_path / "dask")]) == 0
    local = (tmp_path / "local" / "diagram.csv").read_text()
    assert (tmp_path / "dask" / "diagram.csv").read_text() == local
    assert len(local.splitlines()) == 1 + 2 * 2 * 3 * 2
