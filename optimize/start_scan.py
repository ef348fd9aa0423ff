"""The starting-point scan of the optimal-gait search: the smallest amplitude that leaves.

Each family's two-wave gaits on an amplitude grid are tracked by the smooth rollout
(:func:`optimize.rest_branches.track`, with falls) from the inverted state, in ascending
batches; a gait is tracked only until it has left the inverted capture band :data:`BAND`.
The smallest amplitude that leaves — and, under a torque limit, whose smooth inverted branch
holds it — is where the righting NLP starts (:class:`optimize.search.Searcher`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from optimize.families import Family
from optimize.nlp import FOLD_ROLL
from optimize.rest_branches import Branch, RestCalculus, track
from reduced.model.robot import RobotModel

SCAN_AMPLITUDES = math.pi / 48 * np.arange(1, 25)  # [rad] starting-point grid
SCAN_PHASES = 97  # phase samples of the starting-point tracker over one cycle
SCAN_STRIDE = 2  # beyond its first batch the scan tracks every SCAN_STRIDE-th amplitude
SCAN_BATCH = 3  # amplitudes per family tracked together
BAND = (math.pi, FOLD_ROLL)  # [rad] the inverted capture band a start must leave

Start = tuple[float, Branch, bool]  # amplitude [rad], the piece that exits, its exit flag
_Exit = tuple[int, Branch, bool]  # the same with the amplitude's index on the grid


def scan(
    model: RobotModel,
    calc: RestCalculus,
    families: list[Family],
    *,
    a_max: float,
    torque: np.ndarray | None,
    progress: Callable[[int, int], None],
) -> list[tuple[list[Start], bool]]:
    """Per family, the smallest scanned amplitude found whose smooth rollout from the
    inverted state leaves its capture band (:meth:`optimize.rest_branches.Branch.exit_segment`)
    and whose inverted branch holds the torque limit, as ([(amplitude, exit piece, exit flag)],
    True); when no leaving gait holds it, the smallest leaving one and False; ([], True) if
    none leaves.

    The first :data:`SCAN_BATCH` amplitudes are tracked, then every :data:`SCAN_STRIDE`-th,
    in ascending batches of SCAN_BATCH for all families still without a start in one
    :func:`optimize.rest_branches.track` call; then, in one more call for all families, the
    amplitude skipped below a family's first leaving one. This finds the smallest leaving
    amplitude of the full grid unless a skipped one leaves while the next tracked one stays.

    Args:
        model: The robot.
        calc: Its CasADi functions (β and the supported torques).
        families: The gait families (their two-wave gaits are scanned).
        a_max: Largest amplitude scanned [rad].
        torque: Torque limit per joint [N·m], or None.
        progress: ``progress(done, total)`` after each batch.
    """
    amps = SCAN_AMPLITUDES[a_max >= SCAN_AMPLITUDES]
    head = np.arange(min(SCAN_BATCH, len(amps)))
    tail = np.arange(len(amps) - 1, len(head) - 1, -SCAN_STRIDE)[::-1]  # ends at a_max
    batches = [head] + [tail[lo : lo + SCAN_BATCH] for lo in range(0, len(tail), SCAN_BATCH)]
    found: list[_Exit | None] = [None] * len(families)
    leaving: list[_Exit | None] = [None] * len(families)

    def first(i: int, exits: list[_Exit | None], held: bool = True) -> _Exit | None:
        """The first exit of family i (that holds the torque limit, if ``held``)."""
        return next(
            (
                e
                for e in exits
                if e is not None
                and (not held or _holds_torque(calc, families[i], amps[e[0]], e[1], torque))
            ),
            None,
        )

    for done, batch in enumerate(batches, 1):
        todo = [i for i, f in enumerate(found) if f is None]
        if not todo:
            break
        tracked = _exits(model, calc, families, amps, todo, [batch] * len(todo))
        for i, exits in zip(todo, tracked, strict=True):
            leaving[i] = leaving[i] or first(i, exits, held=False)
            found[i] = first(i, exits)
        progress(done, len(batches))
    skipped = {  # untracked amplitudes between the last tracked one and the first leaving
        i: np.arange(max(f[0] - SCAN_STRIDE + 1, len(head)), f[0])
        for i, f in enumerate(found)
        if f is not None
    }
    below = [i for i, k in skipped.items() if len(k)]
    if below:
        finer = [skipped[i] for i in below]
        for i, exits in zip(below, _exits(model, calc, families, amps, below, finer), strict=True):
            found[i] = first(i, exits) or found[i]
    out = []
    for f, g in zip(found, leaving, strict=True):
        start, held = (f, True) if f is not None else (g, g is None)
        out.append(([] if start is None else [(float(amps[start[0]]), *start[1:])], held))
    return out


def _exits(
    model: RobotModel,
    calc: RestCalculus,
    families: list[Family],
    amps: np.ndarray,
    todo: list[int],
    rows: list[np.ndarray],
) -> list[list[_Exit | None]]:
    """Per family ``todo[j]`` and amplitude index k in ``rows[j]``, all tracked in one
    call: (k, exit piece, exit flag), or None where the gait stays in the capture band."""
    thetas = [
        np.array([families[i].from_two_wave(a) for a in amps[r]])
        for i, r in zip(todo, rows, strict=True)
    ]

    def angles(phi: np.ndarray) -> np.ndarray:
        return np.concatenate(
            [families[i].angles_batch(t, phi) for i, t in zip(todo, thetas, strict=True)]
        )

    phases = np.linspace(0.0, 2 * math.pi, SCAN_PHASES)
    branches = iter(track(model, angles, phases, np.array([math.pi, 0.0]), calc.beta, BAND))
    out = []
    for r in rows:
        exits = []
        for k in r:
            exit_ = next(branches).exit_segment(math.pi, FOLD_ROLL)
            exits.append(None if exit_ is None else (int(k), *exit_))
        out.append(exits)
    return out


def _holds_torque(
    calc: RestCalculus,
    family: Family,
    amplitude: float,
    piece: Branch,
    torque: np.ndarray | None,
) -> bool:
    """Whether the smooth inverted branch ``piece`` of the family's two-wave gait of
    ``amplitude`` [rad] stays within the ``torque`` limit [N·m] (True without one)."""
    if torque is None:
        return True
    q = family.angles_batch(family.from_two_wave(amplitude), piece.phases)[0]
    tau = np.array(calc.torques.map(len(q))(q.T, piece.z.T))
    return bool(np.all(np.abs(tau) <= torque[:, None]))
