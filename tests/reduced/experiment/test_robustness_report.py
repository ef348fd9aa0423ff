"""The margin map's CSV rows, its heatmap and the printout of one margin, from hand-made data."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from reduced.errors import InvalidField
from reduced.experiment.robustness import AXES, Evaluation, margin_of
from reduced.experiment.robustness_report import (
    CSV_COLUMNS,
    map_csv,
    margin_key,
    margin_lines,
    read_margins,
    save_margin_heatmap,
)

AMPLITUDES = (math.pi / 4, math.pi / 2)
XIS = (0.0, 0.5)


def _record(amplitude: float, xi: float, p: dict[float, float]) -> dict:
    axis = AXES["torque"]
    evaluated = [Evaluation(v, q, q, 5, 5, [q] * 5) for v, q in p.items()]
    return {"A_rad": amplitude, "xi": xi, **margin_of(axis, evaluated, None).to_dict()}


RECORDS = [
    _record(math.pi / 4, 0.0, {1.0: 1.0, 0.5: 0.8, 0.3: 0.2}),
    _record(math.pi / 2, 0.0, {1.0: 1.0, 0.5: 1.0, 0.3: 0.6}),
    _record(math.pi / 4, 0.5, {1.0: 0.2, 0.5: 0.0, 0.3: 0.0}),
]


def test_csv_rows_read_the_mildest_value_at_the_right_end() -> None:
    """A torque map row names its margin, censoring, evaluations and the P_sr of the mildest
    value — the largest fraction, the last of the ascending evaluations; no margin is empty."""
    lines = map_csv(11.0, RECORDS, AXES["torque"].severe).splitlines()
    assert lines[0] == ",".join(CSV_COLUMNS)
    row = dict(zip(CSV_COLUMNS, lines[1].split(","), strict=True))
    assert row["leg_cm"] == "11" and row["margin"] == "0.5" and row["censored"] == "false"
    assert row["P_sr_mildest"] == "1.0" and row["evaluations"] == "3"
    assert lines[2].split(",")[5:7] == ["0.3", "true"]
    assert lines[3].split(",")[5] == "" and lines[3].split(",")[-1] == "0.2"


def test_read_margins_reads_back_what_map_csv_wrote(tmp_path: Path) -> None:
    """The margins read from a written map are the records' own, by cell; a cell without a
    margin and the rows of another leg are not read."""
    other_leg = [{**r, "margin": 0.9} for r in RECORDS]  # would replace every margin
    (tmp_path / "robustness_torque.csv").write_text(
        map_csv(11.0, RECORDS, AXES["torque"].severe)
        + map_csv(0.0, other_leg, AXES["torque"].severe).split("\n", 1)[1]
    )
    margins = read_margins(tmp_path, 11.0)
    expected = {
        margin_key(r["A_rad"], r["xi"]): {
            "margin": r["margin"], "unit": "fraction of stall", "censored": r["censored"]
        }
        for r in RECORDS
        if r["margin"] is not None
    }  # fmt: skip
    assert margins == {"torque": expected} and len(expected) == 2


@pytest.mark.parametrize(
    ("row", "field", "reason"),
    [
        ("11,0.785,0.0,torque,fraction of stall,abc,false,,3,0,1.0", "line 3 margin", "a number"),
        ("11,0.785,0.0,torque,fraction of stall,0.5,maybe,,3,0,1.0", "line 3 censored", "true"),
        ("11,0.785,0.0,spin,fraction of stall,0.5,false,,3,0,1.0", "line 3 axis", "one of"),
        ("11,0.785,0.0,torque,fraction of stall,0.5,false,,3.5,0,1.0", "line 3 evaluations",
         "integer"),
        ("11,0.785,0.0,torque,fraction of stall,0.5,false,,3,0,7", "line 3 P_sr_mildest", "≤ 1"),
    ],
)  # fmt: skip
def test_a_garbled_margin_csv_names_file_line_and_column(
    tmp_path: Path, row: str, field: str, reason: str
) -> None:
    """A field that does not parse or is out of range is one InvalidField naming the file,
    the line and the column (not a map without that margin)."""
    path = tmp_path / "robustness_torque.csv"
    text = map_csv(11.0, RECORDS[:1], AXES["torque"].severe)
    path.write_text(text + row + "\n")
    with pytest.raises(InvalidField) as err:
        read_margins(tmp_path, 11.0)
    assert err.value.field == field and err.value.source == str(path)
    assert reason in str(err.value) and "\n" not in str(err.value)


def test_a_margin_csv_without_a_column_read_is_refused(tmp_path: Path) -> None:
    """A CSV lacking the margin column names the file and the column."""
    (tmp_path / "robustness_slope.csv").write_text("leg_cm,A_rad,xi,axis,unit,censored\n")
    with pytest.raises(InvalidField, match=r"robustness_slope\.csv: header = .*lacks columns"):
        read_margins(tmp_path, 11.0)


def test_heatmap_is_written(tmp_path: Path) -> None:
    """The margin heatmap of a sparse map (one cell not run) is a PNG at the path given."""
    path = tmp_path / "robustness_torque_leg11cm.png"
    out = save_margin_heatmap(RECORDS, 11.0, AXES["torque"], (AMPLITUDES, XIS), path, "x")
    assert out == path and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_printout_states_the_margin_and_the_note() -> None:
    """One margin's printout: a row per evaluated value, the note given, the margin line."""
    r = {**RECORDS[0], "cell": {"leg_cm": 11.0, "A_rad": math.pi / 4, "xi": 0.0},
         "protocol": {"trials": 5}, "elapsed_s": 0.25}  # fmt: skip
    lines = margin_lines(r, "(note)")
    assert len(lines) == 2 + 3 + 1 + 1 + 1
    assert "(note)" in lines
    assert lines[-2].startswith("margin: 0.5 fraction of stall — lowest servo torque")
    assert lines[-1] == "0.2 s"
