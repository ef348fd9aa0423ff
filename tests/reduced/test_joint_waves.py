"""Per-joint harmonics: the fit reproduces a gait, velocities are the angles' derivative."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from reduced.errors import InvalidField, InvalidValue
from reduced.gait import DEFAULT_PERIOD, Gait
from reduced.joint_waves import JointWaves, read_gait_file

ROLES = ("vertical", "lateral", "vertical", "lateral", "vertical")
ATOL_ANGLE = 1e-12  # [rad] the fit of a sum of harmonics is exact to rounding
RTOL_FD = 1e-6  # central differences of the angles against the velocities
STEP = 1e-5  # [s] finite-difference step
TIMES = np.linspace(0.0, 7.3, 57)  # [s]


@pytest.mark.parametrize(
    "gait",
    [Gait.two_wave(0.6, 0.0), Gait(0.5, 0.2, 0.7, 3.0, 0.4), Gait(1.2, 0.9, -1.1, 5.0)],
)
def test_fit_reproduces_a_two_wave_gait(gait: Gait) -> None:
    """The harmonics fitted to a two-wave gait (one harmonic) give its angles and velocities
    at any time, its phase offset included."""
    waves = JointWaves.fit(gait, ROLES)
    assert len(waves.amplitudes) == 1 and waves.period == gait.period
    np.testing.assert_allclose(
        waves.angles(TIMES, ROLES), gait.angles(TIMES, ROLES), atol=ATOL_ANGLE
    )
    np.testing.assert_allclose(
        waves.velocities(TIMES, ROLES), gait.velocities(TIMES, ROLES), atol=ATOL_ANGLE
    )


def test_second_harmonic_velocities_are_the_derivative() -> None:
    """With a second harmonic and a phase offset, velocities are the time derivative of the
    angles (central differences)."""
    waves = JointWaves(((0.3, 0.1), (0.2, -0.4)), ((0.5, 1.0), (-2.0, 0.3)), 2.5, 0.7)
    roles = ROLES[:2]
    fd = (waves.angles(TIMES + STEP, roles) - waves.angles(TIMES - STEP, roles)) / (2 * STEP)
    np.testing.assert_allclose(waves.velocities(TIMES, roles), fd, rtol=RTOL_FD, atol=1e-9)


def test_dict_round_trip() -> None:
    """to_dict / from_dict give back the same gait."""
    waves = JointWaves.fit(Gait(0.5, 0.2, 0.7, 3.0), ROLES)
    assert JointWaves.from_dict(waves.to_dict()) == waves


class _Offset:
    """A gait with a constant term: no sum of harmonics."""

    period = 4.0

    def angles_at_phase(self, phase: np.ndarray, roles: tuple[str, ...]) -> np.ndarray:
        return 0.1 + 0.2 * np.sin(np.asarray(phase))[:, None] * np.ones(len(roles))


@pytest.mark.parametrize(
    "bad",
    [
        lambda: JointWaves.fit(_Offset(), ROLES),
        lambda: JointWaves(((0.1, 0.2),), ((0.0,),)),
        lambda: JointWaves(((math.nan,),), ((0.0,),)),
        lambda: JointWaves.from_dict({"amplitudes_rad": [[0.1], [0.2, 0.3]], "phases_rad": []}),
        lambda: JointWaves.from_dict({"amplitudes_rad": [0.1]}),
        lambda: JointWaves(((0.1,),), ((0.0,),)).angles(0.0, ROLES),
    ],
)
def test_bad_input_raises_invalid_value(bad: Callable[[], object]) -> None:
    """A gait with a constant term, mismatched shapes, NaN, a broken dict or the wrong number
    of roles raise InvalidValue."""
    with pytest.raises(InvalidValue):
        bad()


FD_SAMPLES = 200_000  # phases per cycle of the finite-difference reference of the peak speed
RTOL_PEAK_FD = 1e-6  # the sampled maximum of central differences lies this close below it
RTOL_PEAK = 1e-12  # exact peaks (analytic, a fitted two-wave gait)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_peak_speed_is_the_largest_finite_difference_speed(seed: int) -> None:
    """For random harmonics (up to 4, one joint at rest), the exact peak speed bounds the
    central differences of the angles over a dense cycle from above, and their largest value
    reaches it."""
    rng = np.random.default_rng(seed)
    K, n = int(rng.integers(1, 5)), 3
    a = rng.uniform(0.0, 0.5, (K, n))
    a[:, 2] = 0.0
    waves = JointWaves(tuple(map(tuple, a)), tuple(map(tuple, rng.uniform(-3, 3, (K, n)))),
                       float(rng.uniform(1.0, 6.0)), float(rng.uniform(-1, 1)))  # fmt: skip
    t = np.linspace(0.0, waves.period, FD_SAMPLES, endpoint=False)
    h = waves.period / FD_SAMPLES
    fd = (waves.angles(t + h, ROLES[:n]) - waves.angles(t - h, ROLES[:n])) / (2 * h)
    sampled = float(np.abs(fd).max())
    peak = waves.peak_speed()
    assert sampled <= peak * (1 + RTOL_PEAK_FD)
    assert sampled >= peak * (1 - RTOL_PEAK_FD)


def test_peak_speed_of_known_waves() -> None:
    """q = sin φ + ¼ sin 2φ peaks at φ = 0 with q̇ = 1.5 ω (its two terms in phase there);
    a fitted two-wave gait has the two-wave peak max(A_lat, A_vert)·ω; a gait at rest 0."""
    waves = JointWaves(((1.0,), (0.25,)), ((0.0,), (0.0,)), 2.0)
    assert waves.peak_speed() == pytest.approx(1.5 * math.pi, rel=RTOL_PEAK)
    gait = Gait(0.5, 0.8, 0.7, 3.0, 0.4)
    fitted = JointWaves.fit(gait, ROLES)
    assert fitted.peak_speed() == pytest.approx(gait.peak_speed(), rel=RTOL_PEAK)
    assert JointWaves(((0.0, 0.0),), ((0.0, 0.0),)).peak_speed() == 0.0


DIGEST = "ab" * 32  # a URDF's SHA-256, as hex
OLD_DIGEST = "cd" * 32


def _gait_file(tmp_path: Path, **fields: object) -> Path:
    """A gait.json of the fields optimal-gait writes for a trial (plus ``fields``; a field
    given as None is left out)."""
    record = {
        "family": "two-wave",
        "A_star_rad": 0.5,
        "xi": 0.7,
        "period_s": 3.0,
        "joint_waves": JointWaves.fit(Gait(0.5, 0.5, 0.7, 3.0), ROLES).to_dict(),
        "leg_cm": 11,
        "P_sr": 1.0,
    } | fields
    path = tmp_path / "gait.json"
    path.write_text(json.dumps({k: v for k, v in record.items() if v is not None}))
    return path


@pytest.mark.parametrize(
    ("names", "expected"),
    [
        ({"urdf_sha256": DIGEST}, DIGEST),
        ({"robot_sha256": OLD_DIGEST}, OLD_DIGEST),
        ({"urdf_sha256": DIGEST, "robot_sha256": OLD_DIGEST}, DIGEST),
    ],
    ids=["urdf_sha256-only", "robot_sha256-only (0.2.0)", "both: urdf_sha256 wins"],
)
def test_gait_file_digest_under_either_name(
    tmp_path: Path, names: dict[str, str], expected: str
) -> None:
    """gait.json names the robot's digest urdf_sha256; a 0.2.0 file has only robot_sha256,
    and that is read as urdf_sha256 too; with both, urdf_sha256 is the one taken."""
    record = read_gait_file(_gait_file(tmp_path, **names))
    assert record["urdf_sha256"] == expected


def test_gait_file_is_read_from_its_folder_with_its_waves(tmp_path: Path) -> None:
    """A folder means its gait.json; the record holds the waves as JointWaves, the numbers
    as floats, the fields a trial does not need as written, and the file read."""
    path = _gait_file(tmp_path, urdf_sha256=DIGEST)
    record = read_gait_file(tmp_path)
    assert record["file"] == str(path)
    assert record["joint_waves"] == JointWaves.fit(Gait(0.5, 0.5, 0.7, 3.0), ROLES)
    assert record["leg_cm"] == 11.0 and isinstance(record["leg_cm"], float)
    assert record["P_sr"] == 1.0


def test_gait_file_period_defaults(tmp_path: Path) -> None:
    """A gait.json without period_s plays at the default period."""
    assert (
        read_gait_file(_gait_file(tmp_path, urdf_sha256=DIGEST, period_s=None))["period_s"]
        == DEFAULT_PERIOD
    )


@pytest.mark.parametrize(
    ("fields", "field", "reason"),
    [
        ({}, "urdf_sha256", "is missing (and so is robot_sha256"),
        ({"urdf_sha256": 7}, "urdf_sha256", "must be a non-empty string"),
        ({"urdf_sha256": DIGEST, "leg_cm": "11"}, "leg_cm", "must be a finite number ≥ 0 [cm]"),
        ({"urdf_sha256": DIGEST, "joint_waves": None}, "joint_waves", "is missing"),
        ({"urdf_sha256": DIGEST, "joint_waves": []}, "joint_waves", "must be a table"),
        (
            {
                "urdf_sha256": DIGEST,
                "joint_waves": {"amplitudes_rad": [[0.1] * 5], "phases_rad": [[0.0] * 4]},
            },
            "joint_waves.phases_rad",
            "must have shape [1, 5]",
        ),
    ],
)
def test_a_bad_gait_file_names_file_and_field(
    tmp_path: Path, fields: dict, field: str, reason: str
) -> None:
    """A missing digest, a wrong type or shape: one line naming the file and the field."""
    path = _gait_file(tmp_path, **fields)
    with pytest.raises(InvalidField) as err:
        read_gait_file(path)
    assert err.value.field == field and err.value.source == str(path)
    assert str(err.value).startswith(f"{path}: {field} = ") and reason in str(err.value)
    assert "\n" not in str(err.value)
