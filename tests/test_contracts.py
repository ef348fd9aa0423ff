"""Contract suites: every gait keeps the gait protocol, and both diagram producers round-trip
through the one diagram.csv codec.

**Gaits.** Every class the tree plays as a gait (:class:`reduced.gait.GaitLike`) passes one
parametrized suite: it has every member of the protocol, its angles at times are its angles at
phases ωt, its velocities are the derivative of its angles, its peak speed is the largest
speed it commands, ``dataclasses.replace(gait, phase=φ)`` shifts it by φ (the simulator adds a
trial's phase offset so), and it is periodic with its period.

**Diagrams.** A predicted diagram (``landscape.diagram.predict_diagram``) and a simulated one
(``validation.store.write_diagram`` of trial rows) written and read back with
:meth:`reduced.diagram.table.Diagram.read_csv` give the P_sr, legs, amplitudes and ξ they
were written with, bit for bit, also from a file whose trial index is the old ``replica``.
"""

from __future__ import annotations

import ast
import csv
import dataclasses
import math
import struct
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from landscape.diagram import predict_diagram
from optimize.families import FAMILIES, Family, FamilyGait
from reduced.diagram.codec import LEGACY_TRIAL, MATCH_DIGITS, TRIAL_MEASURES
from reduced.diagram.table import Diagram, cell_median
from reduced.experiment.robustness import JitteredGait, jitter_offsets
from reduced.gait import Gait, GaitLike
from reduced.joint_waves import JointWaves
from reduced.model.robot import RobotModel
from reduced.protocol import GRID_AMPLITUDES, GRID_XIS, Grid, Protocol, p_sr
from validation.store import TrialRow, write_diagram

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("reduced", "landscape", "optimize", "validation", "righting")
ROLES = ("vertical", "lateral") * 4 + ("vertical",)  # the reference robot's joint roles
N = len(ROLES)

ATOL_ANGLE = 1e-12  # [rad] the same angle computed two ways
ATOL_RATE = 1e-7  # [rad/s] velocity against central differences of step FD_STEP
FD_STEP = 1e-5  # [s] central-difference step: truncation ~1e-10, rounding ~1e-11 [rad/s]
PEAK_BOUND_RTOL = 1e-9  # no sampled speed may exceed peak_speed() by more than this
PEAK_REACH_RTOL = 1e-4  # the densest sampled speed is within this of peak_speed()
PEAK_SAMPLES = 8192  # phases per cycle at which the peak speed is looked for


def _family_gait(name: str) -> FamilyGait:
    """A gait of family ``name`` with seeded parameters (amplitudes in [0.1, 0.6] rad)."""
    family = Family(name, ROLES, xi=0.4)
    rng = np.random.default_rng(FAMILIES.index(name))
    theta = rng.uniform(-1.0, 1.0, family.n_params)
    theta[family.amplitude_indices] = rng.uniform(0.1, 0.6, len(family.amplitude_indices))
    return FamilyGait(family, tuple(float(x) for x in theta), period=3.0, phase=0.4)


def _joint_waves() -> JointWaves:
    """Three harmonics with seeded amplitudes [rad] and phases [rad] per joint."""
    rng = np.random.default_rng(11)
    amplitudes = rng.uniform(0.0, 0.4, (3, N))
    phases = rng.uniform(-math.pi, math.pi, (3, N))
    return JointWaves(tuple(map(tuple, amplitudes)), tuple(map(tuple, phases)), 3.5, 0.7)


GAITS: dict[str, Callable[[], GaitLike]] = {
    "Gait": lambda: Gait(A_lat=0.7, A_vert=0.4, xi=0.6, period=3.0, phase=0.3),
    "Gait-tail-position-dorsal": lambda: Gait(
        0.5, 0.8, -0.4, 2.5, -1.1, index_from="tail", phase_index="position", vertical_sign=-1
    ),
    "JointWaves": _joint_waves,
    "JitteredGait": lambda: JitteredGait(
        0.6, 0.6, 0.3, 4.0, 0.2, offsets=jitter_offsets(7, N, 0.4)
    ),
    **{f"FamilyGait-{name}": (lambda name=name: _family_gait(name)) for name in FAMILIES},
}


@pytest.fixture(params=sorted(GAITS), scope="module")
def gait(request: pytest.FixtureRequest) -> GaitLike:
    """Each gait of the suite."""
    return GAITS[request.param]()


def _protocol_members() -> dict[str, bool]:
    """The members of :class:`GaitLike`, each mapped to whether it is a property."""
    return {
        name: isinstance(value, property)
        for name, value in vars(GaitLike).items()
        if not name.startswith("_")
    }


def _gait_classes() -> set[str]:
    """Every class of the packages that defines ``angles_at_phase`` or derives from one
    that does, protocols excepted, as ``module.Class``."""
    defined: dict[str, tuple[str, list[str], bool]] = {}  # name → (module, bases, plays)
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            module = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.ClassDef):
                    bases = [ast.unparse(b).split(".")[-1] for b in node.bases]
                    methods = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
                    defined[node.name] = (module, bases, "angles_at_phase" in methods)
    gaits = {n for n, (_, bases, plays) in defined.items() if plays and "Protocol" not in bases}
    while True:  # classes deriving from a gait class are gaits
        more = {n for n, (_, bases, _) in defined.items() if set(bases) & gaits} - gaits
        if not more:
            return {f"{defined[n][0]}.{n}" for n in gaits}
        gaits |= more


def test_the_suite_covers_every_gait_class_of_the_tree() -> None:
    """Each class the packages play as a gait (it defines ``angles_at_phase``, or derives
    from a class that does) has a case in the suite, and every family of
    ``optimize.families.FAMILIES`` has one."""
    covered = {f"{type(g).__module__}.{type(g).__qualname__}" for g in map(
        lambda make: make(), GAITS.values()
    )}  # fmt: skip
    assert _gait_classes() == covered
    assert {g().family.name for n, g in GAITS.items() if n.startswith("FamilyGait")} == set(
        FAMILIES
    )


def test_the_protocol_is_the_documented_one() -> None:
    """``GaitLike`` declares the period, phase and ω as properties and the angles, angles at
    phases, velocities and peak speed as methods: what the suite checks."""
    assert _protocol_members() == {
        "period": True,
        "phase": True,
        "omega": True,
        "angles": False,
        "angles_at_phase": False,
        "velocities": False,
        "peak_speed": False,
    }


def test_a_gait_has_every_member_of_the_protocol(gait: GaitLike) -> None:
    """Every ``GaitLike`` member exists: the properties are finite numbers, the methods
    callables (a gait lacking ``peak_speed`` fails here)."""
    for name, is_property in _protocol_members().items():
        assert hasattr(gait, name), name
        value = getattr(gait, name)
        if is_property:
            assert isinstance(value, float | int) and math.isfinite(value), name
        else:
            assert callable(value), name
    assert gait.period > 0
    assert gait.omega == pytest.approx(2.0 * math.pi / gait.period, rel=1e-15)


def test_shapes_are_samples_by_joints(gait: GaitLike) -> None:
    """Angles, angles at phases and velocities are (len(t), n_joints), a scalar time one row."""
    t = np.linspace(0.0, gait.period, 13)
    for values in (
        gait.angles(t, ROLES),
        gait.angles_at_phase(gait.omega * t, ROLES),
        gait.velocities(t, ROLES),
    ):
        assert np.shape(values) == (len(t), N)
    for scalar in (gait.angles(0.7, ROLES), gait.angles_at_phase(0.7, ROLES)):
        assert np.shape(scalar) == (1, N)
    assert np.shape(gait.velocities(0.7, ROLES)) == (1, N)


def test_angles_at_times_are_angles_at_phase_omega_t(gait: GaitLike) -> None:
    """``angles(t)`` equals ``angles_at_phase(ωt)``, before, within and after one cycle."""
    t = np.linspace(-1.3, 2.4 * gait.period, 37)
    np.testing.assert_allclose(
        gait.angles(t, ROLES), gait.angles_at_phase(gait.omega * t, ROLES), rtol=0, atol=ATOL_ANGLE
    )


def test_velocities_are_central_differences_of_the_angles(gait: GaitLike) -> None:
    """``velocities(t)`` equals (q(t + h) − q(t − h)) / 2h of the angles."""
    t = np.linspace(0.0, gait.period, 29)
    fd = (gait.angles(t + FD_STEP, ROLES) - gait.angles(t - FD_STEP, ROLES)) / (2 * FD_STEP)
    np.testing.assert_allclose(gait.velocities(t, ROLES), fd, rtol=0, atol=ATOL_RATE)


def test_peak_speed_bounds_every_speed_and_is_reached(gait: GaitLike) -> None:
    """No joint speed sampled densely over a cycle exceeds ``peak_speed()``, and the largest
    is within PEAK_REACH_RTOL of it."""
    t = np.arange(PEAK_SAMPLES) / PEAK_SAMPLES * gait.period
    fastest = float(np.abs(gait.velocities(t, ROLES)).max())
    peak = gait.peak_speed()
    assert fastest <= peak * (1 + PEAK_BOUND_RTOL)
    assert fastest >= peak * (1 - PEAK_REACH_RTOL)


@pytest.mark.parametrize("phi", [1.234, -2.5])
def test_replacing_the_phase_shifts_the_gait(gait: GaitLike, phi: float) -> None:
    """``dataclasses.replace(gait, phase=φ)`` is the same gait shifted by φ − φ0 in phase
    (angles and velocities), with the same period and peak speed."""
    shifted = dataclasses.replace(gait, phase=phi)
    assert type(shifted) is type(gait) and shifted.phase == phi
    assert shifted.period == gait.period
    phase = np.linspace(0.0, 2.0 * math.pi, 23)
    np.testing.assert_allclose(
        shifted.angles_at_phase(phase, ROLES),
        gait.angles_at_phase(phase + (phi - gait.phase), ROLES),
        rtol=0,
        atol=ATOL_ANGLE,
    )
    t = phase / gait.omega
    np.testing.assert_allclose(
        shifted.velocities(t, ROLES),
        gait.velocities(t + (phi - gait.phase) / gait.omega, ROLES),
        rtol=0,
        atol=ATOL_ANGLE * gait.omega * 10,
    )
    assert shifted.peak_speed() == pytest.approx(gait.peak_speed(), rel=PEAK_BOUND_RTOL)


def test_a_gait_repeats_after_its_period(gait: GaitLike) -> None:
    """The angles at t + T are those at t, and the angles at phase φ + 2π those at φ."""
    t = np.linspace(0.0, gait.period, 17)
    np.testing.assert_allclose(
        gait.angles(t + gait.period, ROLES), gait.angles(t, ROLES), rtol=0, atol=ATOL_ANGLE
    )
    phase = gait.omega * t
    np.testing.assert_allclose(
        gait.angles_at_phase(phase + 2 * math.pi, ROLES),
        gait.angles_at_phase(phase, ROLES),
        rtol=0,
        atol=ATOL_ANGLE,
    )


# ---- the diagram codec ----------------------------------------------------------------------
LEGS_CM = (0.0, 11.0)  # [cm]
AMPLITUDES = (float(GRID_AMPLITUDES[2]), 0.45)  # [rad] π/8 of the protocol's grid, and 0.45
XIS = (0.0, float(GRID_XIS[3]))
TRIALS = 3


def _bits(values: np.ndarray) -> bytes:
    """The IEEE 754 bits of an array of floats (NaN payloads included)."""
    return struct.pack(f"<{np.size(values)}d", *np.ravel(values))


@pytest.fixture(scope="module")
def predicted(
    tmp_path_factory: pytest.TempPathFactory, limbless: RobotModel, legged: RobotModel
) -> tuple[Path, Diagram]:
    """A predicted diagram of both reference robots on the tiny grid, with its measures,
    written as ``landscape diagram`` writes it."""
    diagram = predict_diagram(
        [(LEGS_CM[0], limbless), (LEGS_CM[1], legged)],
        Grid(AMPLITUDES, XIS),
        Protocol(trials=TRIALS, seed=5),
        steps_per_cycle=96,
        efficiency=True,
    )
    path = tmp_path_factory.mktemp("predicted") / "diagram.csv"
    diagram.write_csv(path)
    return path, diagram


def _row(leg: float, a: float, xi: float, trial: int, rolls: float, valid: bool) -> TrialRow:
    """A simulated trial as the sweep stores it (health and timing made up, measures set)."""
    return TrialRow(
        leg_cm=leg, A_rad=a, xi=xi, trial=trial, seed=1000 + trial, rolls_per_cycle=rolls,
        rightings=int(rolls > 0.5), valid=valid, health="ok" if valid else "tracking",
        lateral_bl_per_cycle=0.01, displacement_bl_per_cycle=0.02, tracking_error_rad=0.03,
        settle_s=0.5, steps=240, wall_s=1.5, time_to_right_s=rolls / 3.0, work_J=rolls / 7.0,
        work_to_right_J=rolls / 11.0, peak_torque_Nm=rolls / 13.0, work_per_righting_J=rolls / 17.0,
    )  # fmt: skip


def _valid(i: int, j: int, k: int, trial: int) -> bool:
    """Whether a simulated trial is valid: cell (0, 1, 0) has none, cells (1, 0, ·) lose
    their last trial."""
    return (i, j, k) != (0, 1, 0) and (i, j, trial) != (1, 0, TRIALS - 1)


@pytest.fixture(scope="module")
def simulated(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Diagram]:
    """A simulated diagram on the same grid from trial rows (seeded rolls; one cell with no
    valid trial, one with one invalid trial), written as ``validate sweep`` writes it, and
    the diagram the rows make: P_sr the protocol's of the valid trials, the medians those of
    their measures."""
    rng = np.random.default_rng(3)
    shape = (len(LEGS_CM), len(AMPLITUDES), len(XIS))
    p = np.full(shape, np.nan)
    medians = {name: np.full(shape, np.nan) for name in TRIAL_MEASURES}
    rows = []
    for i, j, k in np.ndindex(shape):
        cell = [
            _row(
                LEGS_CM[i],
                AMPLITUDES[j],
                XIS[k],
                r,
                float(rng.uniform(-1.2, 1.2)),
                _valid(i, j, k, r),
            )
            for r in range(TRIALS)
        ]
        rows += cell
        kept = [row for row in cell if row.valid]
        if kept:
            p[i, j, k] = p_sr([row.rolls_per_cycle for row in kept])
            for name in TRIAL_MEASURES:
                medians[name][i, j, k] = cell_median([getattr(row, name) for row in kept])
    path = tmp_path_factory.mktemp("simulated") / "diagram.csv"
    write_diagram(path, rows[::-1])  # in any order: the store sorts them
    return path, Diagram(
        np.array(LEGS_CM), np.array(AMPLITUDES), np.array(XIS), p, measures=medians
    )


PRODUCERS = ("predicted", "simulated")


def _written(request: pytest.FixtureRequest, producer: str) -> tuple[Path, Diagram]:
    """The file a producer wrote and the diagram it wrote into it."""
    return request.getfixturevalue(producer)


def _assert_same(back: Diagram, want: Diagram) -> None:
    """Legs, P_sr and the measures' medians bit for bit; A and ξ as the codec matches cells,
    rounded to MATCH_DIGITS decimals (the same bits for values written with no more)."""
    assert _bits(back.legs_cm) == _bits(want.legs_cm)
    assert _bits(back.amplitudes) == _bits(np.round(want.amplitudes, MATCH_DIGITS))
    assert _bits(back.xis) == _bits(np.round(want.xis, MATCH_DIGITS))
    assert _bits(back.p_sr) == _bits(want.p_sr)
    assert sorted(back.measures) == sorted(want.measures)
    for name, grid in want.measures.items():
        assert _bits(back.measures[name]) == _bits(grid), name


@pytest.mark.parametrize("producer", PRODUCERS)
def test_a_diagram_reads_back_as_it_was_written(
    request: pytest.FixtureRequest, producer: str
) -> None:
    """``Diagram.read_csv`` of either side's file gives the legs, P_sr (NaN where a cell has
    no valid trial) and per-cell medians it was written with, bit for bit, and its A and ξ
    (0.45 rad and every ξ bit for bit; π/8 as its MATCH_DIGITS-decimal rounding)."""
    path, written = _written(request, producer)
    back = Diagram.read_csv(path)
    _assert_same(back, written)
    assert np.isnan(back.p_sr).any() == (producer == "simulated")
    assert _bits(back.amplitudes[1:]) == _bits(np.array(AMPLITUDES[1:]))
    assert _bits(back.xis) == _bits(np.array(XIS))


def test_both_producers_read_back_onto_the_same_axes(
    predicted: tuple[Path, Diagram], simulated: tuple[Path, Diagram]
) -> None:
    """The predicted and the simulated file of the same cells read back with the same legs,
    A and ξ, bit for bit: their cells pair up one to one (what ``validate compare`` needs)."""
    a, b = Diagram.read_csv(predicted[0]), Diagram.read_csv(simulated[0])
    for axis in ("legs_cm", "amplitudes", "xis"):
        assert _bits(getattr(a, axis)) == _bits(getattr(b, axis)), axis


@pytest.mark.parametrize("producer", PRODUCERS)
def test_a_file_with_the_old_replica_column_reads_the_same(
    request: pytest.FixtureRequest, producer: str, tmp_path: Path
) -> None:
    """The same file with its trial index named ``replica`` (predicted files before 0.3.0)
    reads as the same diagram."""
    path, written = _written(request, producer)
    with path.open(newline="") as fh:
        table = list(csv.reader(fh))
    assert "trial" in table[0] and LEGACY_TRIAL not in table[0]
    table[0] = [LEGACY_TRIAL if c == "trial" else c for c in table[0]]
    old = tmp_path / "diagram.csv"
    with old.open("w", newline="") as fh:
        csv.writer(fh).writerows(table)
    _assert_same(Diagram.read_csv(old), written)
