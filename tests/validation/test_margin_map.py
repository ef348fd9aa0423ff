"""The margin map's journal: one CSV line per cell, and an earlier release's JSON lines."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from validation.cli import main
from validation.margin_map import open_journal


def _record(a: float, xi: float, margin: float | None) -> dict:
    """A cell's record as the map journals it (the shape of Margin.to_dict, trimmed)."""
    evaluated = [{"value": 0.0, "p_sr": 1.0, "rights": True}, {"value": 30.0, "p_sr": None}]
    return {"A_rad": a, "xi": xi, "axis": "roll", "margin": margin, "censored": False,
            "evaluated": evaluated, "non_monotone": []}  # fmt: skip


def test_cells_round_trip_through_the_journal(tmp_path: Path) -> None:
    """A cell's record, nested lists and nulls included, reads back equal after reopening."""
    records = [_record(math.pi / 4, 0.0, 15.0), _record(0.1 + 0.2, 0.5, None)]
    journal = open_journal(tmp_path, "robustness_roll")
    assert all(journal.append(r) for r in records)
    assert not journal.append(records[0])
    assert open_journal(tmp_path, "robustness_roll").rows == records
    lines = (tmp_path / "robustness_roll.journal").read_text().splitlines()
    assert lines[0] == "A_rad,xi,margin_json" and len(lines) == 3


def test_an_earlier_json_lines_journal_is_read_once_then_removed(tmp_path: Path) -> None:
    """The cells of a robustness_<axis>.jsonl (its torn last line skipped) move into the
    journal at the next opening and the old file is gone; a journal already holding a cell
    keeps it once."""
    records = [_record(math.pi / 6, 0.0, 30.0), _record(math.pi / 4, 0.0, None)]
    open_journal(tmp_path, "robustness_roll").append(records[0])
    lines = [json.dumps(r) for r in records]
    (tmp_path / "robustness_roll.jsonl").write_text("\n".join(lines) + "\n" + lines[1][:20])
    journal = open_journal(tmp_path, "robustness_roll")
    assert journal.rows == records
    assert not (tmp_path / "robustness_roll.jsonl").exists()
    assert open_journal(tmp_path, "robustness_roll").rows == records


def test_a_map_of_an_earlier_release_resumes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A map folder whose cells are journaled as JSON lines (as before 0.3.0) resumes: nothing
    is run again and the same CSV is written."""
    argv = ["robustness", "--leg", "0", "--axis", "roll", "--values", "0,30", "--map"]
    argv += ["--amplitudes", "pi/4", "--xis", "0", "--trials", "1", "--cycles", "1"]
    argv += ["--workers", "1", "--out", str(tmp_path), "--json", "--quiet"]
    assert main(argv) == 0
    capsys.readouterr()
    csv = (tmp_path / "robustness_roll.csv").read_text()
    rows = open_journal(tmp_path, "robustness_roll").rows
    (tmp_path / "robustness_roll.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    (tmp_path / "robustness_roll.journal").unlink()
    assert main(argv) == 0
    again = json.loads(capsys.readouterr().out)
    assert (again["ran"], again["resumed"]) == (0, 1)
    assert (tmp_path / "robustness_roll.csv").read_text() == csv
