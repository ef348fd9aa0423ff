"""The sweep: seeded determinism, interruption and resumption, the stored files."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from reduced import protocol
from reduced.diagram.table import Diagram
from reduced.errors import InvalidValue
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import Grid, Protocol
from reduced.run.engine import LocalEngine
from reduced.run.job import RunContext
from validation import health
from validation.store import COLUMNS, DIAGRAM, JOURNAL, LEGACY_COLUMNS, META, Journal, read_rows
from validation.sweep import sweep

AMPLITUDES = [math.pi / 4]
XIS = [0.0, 1.0]
CYCLES = 1.0
WEAK_STALL_TORQUE = 0.01  # [N·m] servos too weak to follow the gait


def _table(path: Path) -> list[dict[str, str]]:
    """Rows of a CSV file without the wall-clock column (the only one that varies)."""
    with open(path, newline="") as fh:
        return [{k: v for k, v in row.items() if k != "wall_s"} for row in csv.DictReader(fh)]


def _run(limbless: RobotModel, out: Path, **kwargs: object) -> list:
    grid = Grid(tuple(AMPLITUDES), tuple(XIS))
    proto = Protocol(trials=1, cycles=CYCLES, seed=kwargs.pop("seed", 0))
    return sweep({0.0: limbless}, out, grid, proto, run=RunContext(LocalEngine(1)), **kwargs)


@pytest.fixture(scope="module")
def reference(limbless: RobotModel, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One uninterrupted 2-cell × 1-trial sweep."""
    out = tmp_path_factory.mktemp("reference")
    _run(limbless, out)
    return out


def test_same_seed_gives_the_same_diagram(
    limbless: RobotModel, reference: Path, tmp_path: Path
) -> None:
    """Two sweeps with the same seed write identical diagram.csv (wall time aside)."""
    _run(limbless, tmp_path)
    assert _table(tmp_path / DIAGRAM) == _table(reference / DIAGRAM)


def test_interrupted_sweep_resumes_to_the_same_rows(
    limbless: RobotModel, reference: Path, tmp_path: Path
) -> None:
    """A sweep stopped after its first trial and rerun holds each trial exactly once."""

    def stop(row: object, finished: int, total: int) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _run(limbless, tmp_path, on_row=stop)
    assert len(read_rows(tmp_path / JOURNAL)) == 1
    rows = _run(limbless, tmp_path)
    keys = [r.key() for r in read_rows(tmp_path / JOURNAL)]
    assert len(keys) == len(set(keys)) == len(rows) == len(AMPLITUDES) * len(XIS)
    assert _table(tmp_path / DIAGRAM) == _table(reference / DIAGRAM)
    meta = json.loads((tmp_path / META).read_text())
    assert meta["summary"]["ran"] == 1


def test_diagram_columns_and_cell_p_sr(reference: Path) -> None:
    """diagram.csv starts with the shared columns and repeats the cell's P_sr on its rows."""
    with open(reference / DIAGRAM, newline="") as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
    assert reader.fieldnames[:7] == [
        "leg_cm",
        "A_rad",
        "xi",
        "trial",
        "seed",
        "rolls_per_cycle",
        "P_sr",
    ]
    for row in rows:
        expected = protocol.p_sr([float(row["rolls_per_cycle"])])
        assert float(row["P_sr"]) == expected
        seed = protocol.trial_seed(0, 0.0, float(row["A_rad"]), float(row["xi"]), 0)
        assert int(row["seed"]) == seed


def test_metadata_describes_the_run(limbless: RobotModel, reference: Path) -> None:
    """meta.json holds the robot hash, package versions and protocol constants."""
    import hashlib

    meta = json.loads((reference / META).read_text())
    assert (
        meta["fingerprint"]["robots"]["0.0"] == hashlib.sha256(limbless.urdf.encode()).hexdigest()
    )
    assert meta["protocol"]["cycles"] == CYCLES
    assert "pybullet" in meta["versions"]
    assert meta["summary"]["trials"] == len(AMPLITUDES) * len(XIS)
    assert meta["fingerprint"]["health"]["TRACKING_ERROR_MAX"] == health.TRACKING_ERROR_MAX
    assert meta["summary"]["invalid_by_state"] == {}


def test_resume_under_other_health_bounds_is_refused(
    limbless: RobotModel, reference: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Stored verdicts were made under the stored bounds: a new bound needs a new sweep."""
    monkeypatch.setattr(health, "TRACKING_ERROR_MAX", 2 * health.TRACKING_ERROR_MAX)
    with pytest.raises(InvalidValue, match="health"):
        _run(limbless, reference)


def test_tracking_failures_are_invalid_and_counted(tmp_path: Path) -> None:
    """Trials whose joints cannot follow are stored invalid (tracking), out of P_sr, counted."""
    reference = Morphology.reference(0.0)
    weak = replace(reference, module=replace(reference.module, stall_torque=WEAK_STALL_TORQUE))
    rows = _run(RobotModel.from_morphology(weak), tmp_path)
    assert all(not r.valid and health.state_of(r.health) == "tracking" for r in rows)
    assert all(math.isnan(float(row["P_sr"])) for row in _table(tmp_path / DIAGRAM))
    meta = json.loads((tmp_path / META).read_text())
    assert meta["summary"]["invalid_by_state"] == {"tracking": len(rows)}


def test_resume_with_other_settings_is_refused(limbless: RobotModel, reference: Path) -> None:
    """A directory holding a sweep with another seed is not mixed with a new one."""
    with pytest.raises(InvalidValue, match="seed"):
        _run(limbless, reference, seed=99)


def test_sweep_of_an_older_simulation_revision_is_refused(
    limbless: RobotModel, reference: Path, tmp_path: Path
) -> None:
    """A folder simulated before the links' friction was applied (no revision in its config
    fingerprint) holds other physics for the same settings: it is not resumed into."""
    for name in (META, JOURNAL):
        (tmp_path / name).write_text((reference / name).read_text())
    meta = json.loads((tmp_path / META).read_text())
    del meta["fingerprint"]["config"]["revision"]
    (tmp_path / META).write_text(json.dumps(meta))
    with pytest.raises(InvalidValue, match="config"):
        _run(limbless, tmp_path)


def test_torn_journal_line_is_dropped(reference: Path, tmp_path: Path) -> None:
    """A journal whose last line was cut mid-write keeps its complete rows only."""
    text = (reference / JOURNAL).read_text()
    torn = tmp_path / JOURNAL
    torn.write_text(text + text.splitlines()[1][:10])
    journal = Journal(torn)
    assert len(journal.rows) == len(text.splitlines()) - 1
    assert torn.read_text() == text
    assert torn.read_text().splitlines()[0] == ",".join(COLUMNS)


@pytest.mark.slow
def test_parallel_sweep_equals_serial(
    limbless: RobotModel, legged: RobotModel, tmp_path: Path
) -> None:
    """Full-protocol trials on 2 workers give the rows of a serial run, both leg lengths."""
    models = {0.0: limbless, 11.0: legged}
    grid, proto = Grid((math.pi / 6, math.pi / 3), (0.0, 0.8)), Protocol(trials=2)
    sweep(models, tmp_path / "serial", grid, proto, run=RunContext(LocalEngine(1)))
    sweep(models, tmp_path / "pooled", grid, proto, run=RunContext(LocalEngine(2)))
    assert _table(tmp_path / "serial" / DIAGRAM) == _table(tmp_path / "pooled" / DIAGRAM)


def test_start_enters_the_fingerprint_only_when_not_default(
    limbless: RobotModel, reference: Path, tmp_path: Path
) -> None:
    """A default-start folder's fingerprint has no start keys (old folders stay resumable);
    a straight start is recorded, and resuming the default folder with it is refused."""
    meta = json.loads((reference / META).read_text())
    assert "start" not in meta["fingerprint"] and "start_phase" not in meta["fingerprint"]
    assert meta["protocol"]["start"] == "settled"
    grid = Grid((math.pi / 4,), (0.0,))
    straight = Protocol(trials=1, cycles=0.1, start="straight", start_phase=math.pi / 2)
    sweep({0.0: limbless}, tmp_path, grid, straight, run=RunContext(LocalEngine(1)))
    meta = json.loads((tmp_path / META).read_text())
    assert meta["fingerprint"]["start"] == "straight"
    assert meta["fingerprint"]["start_phase"] == math.pi / 2
    resumed = Protocol(trials=1, cycles=CYCLES, start="straight")
    with pytest.raises(InvalidValue, match="start"):
        sweep({0.0: limbless}, reference, Grid(tuple(AMPLITUDES), tuple(XIS)), resumed)


def test_sweep_of_an_older_version_resumes_with_nan_measures(
    limbless: RobotModel, reference: Path, tmp_path: Path
) -> None:
    """A folder whose trials.csv predates the measures resumes as the same sweep (nothing
    rerun, not refused as foreign); its diagram holds the trials with the measures NaN."""
    for name in (META, JOURNAL):
        (tmp_path / name).write_text((reference / name).read_text())
    with open(reference / JOURNAL, newline="") as fh:
        table = list(csv.DictReader(fh))
    with open(tmp_path / JOURNAL, "w", newline="") as fh:
        out = csv.DictWriter(fh, LEGACY_COLUMNS, extrasaction="ignore", lineterminator="\n")
        out.writeheader()
        out.writerows(table)
    rows = _run(limbless, tmp_path)
    assert json.loads((tmp_path / META).read_text())["summary"]["ran"] == 0
    assert len(rows) == len(AMPLITUDES) * len(XIS)
    assert all(math.isnan(r.work_J) for r in rows)
    old = {k: v for k, v in _table(tmp_path / DIAGRAM)[0].items() if k in LEGACY_COLUMNS}
    assert old == {k: v for k, v in _table(reference / DIAGRAM)[0].items() if k in old}
    assert _table(tmp_path / DIAGRAM)[0]["work_J"] == "nan"
    assert np.isnan(Diagram.read_csv(tmp_path).measures["work_J"]).all()


def test_diagram_has_the_measures_of_its_trials(reference: Path) -> None:
    """A new sweep's diagram.csv holds each trial's work and peak torque (finite, > 0), and
    its Diagram the cells' medians: with one trial per cell, that trial's values."""
    table = _table(reference / DIAGRAM)
    d = Diagram.read_csv(reference)
    for row in table:
        assert float(row["work_J"]) > 0.0 and float(row["peak_torque_Nm"]) > 0.0
        a = int(np.argmin(np.abs(d.amplitudes - float(row["A_rad"]))))
        at = (0, a, XIS.index(float(row["xi"])))
        for name in ("work_J", "time_to_right_s"):
            np.testing.assert_equal(d.measures[name][at], float(row[name]))
    assert any(int(row["rightings"]) != 0 for row in table)
