r"""The righting controller: the code a robot runs at its servo rate (NumPy only).

``Controller(plan).step(imu, joint_angles, t) -> joint_targets`` takes what a real robot has —
an IMU on the head link (gravity in the head frame [m/s²], angular rate [rad/s], noisy and
biased) and the servos' measured joint angles [rad] — and returns the joint targets [rad] to
command, or ``None`` when the controller is not in charge (upright: it does nothing). This
module imports NumPy, the standard library and the NumPy-only :mod:`reduced.model.kinematics`
and :mod:`reduced.model.floor`, so it runs on the robot's own computer; a tick takes well under
1 ms (``benchmarks/righting_tick.py``).

**Roll estimate.** World up u in the head frame comes from a complementary filter: turned by the
gyroscope each tick (u ← u − (ω × u)Δt) and pulled towards minus the accelerometer's gravity
with time constant ``detection.filter_s``, the pull skipped while the measured |g| is more than
:data:`ACCEPT_GRAVITY` off g (:data:`reduced.model.floor.GRAVITY`; free fall, impacts). The
chain's forward kinematics (:class:`reduced.model.kinematics.Kinematics`), from the plan's joint
placements and axes, gives every link's rotation and origin in the head frame; γ is the chord
measure of :mod:`reduced.model.roll` (:func:`reduced.model.kinematics.chord_roll`: a: head → tail
origins, e₁ = up minus its a-component, e₂ = a × e₁, γ = atan2(Σ d_k·e₂, Σ d_k·e₁) with d_k the
links' dorsal axes), unwrapped tick to tick. |γ| wrapped to [0, π] is the distance from upright δ.

**States** (:attr:`Controller.state`) and **rules**, checked each tick in this order:

- ``watch`` (upright, or not yet known to be tipped): returns ``None``. When δ ≥ ``tipped_rad``
  without a break for ``dwell_s``, the robot is tipped: the first attempt of the plan's ladder
  is chosen and the controller goes to ``blend``. Noise that dips below the threshold restarts
  the dwell; nothing is ever done from upright.
- ``blend``: the targets move from the posture the robot is in (the measured angles when the
  controller took over) to the attempt's starting posture q(ψ0), every joint at most
  ``speed_fraction`` × its no-load speed × the tick's Δt per tick. ψ0 is, of the attempt's start
  phases (one-shot: 0 only), the one with the least blend time from the current posture plus the
  time to right predicted from it (the plan's ``phase_times_s``; negated phases when the gait is
  played backwards, its mirror image). The roll direction d (+1: the gait forward, −1: backward,
  which mirrors it) is chosen to roll the short way back: on its side (δ < ``inverted_rad``)
  towards γ = 0 given the attempt's predicted roll sign; inverted, forward. A ``reverse``
  attempt takes the other direction. When the targets reach q(ψ0) → ``roll``.
- ``roll``: the targets follow the gait q(ψ), ψ advancing by d ω Δt per tick from ψ0
  (speed-limited like every command). Progress is watched in δ: every improvement of the best δ
  by ``progress_rad`` resets the stall clock. When δ ≤ ``upright_rad`` without a break for
  ``confirm_s`` (a body rolling through upright is not yet upright) → ``recover``. When the
  stall clock passes the attempt's ``stall_s`` or the attempt its ``deadline_s``, the controller
  escalates to the next attempt of the ladder (larger amplitude, another ξ, the other strategy,
  the other roll direction; after the last it starts the ladder again) → ``blend``.
- ``recover``: upright; the targets hold the posture the robot was in until it is still (δ ≤
  ``upright_rad`` and head rate below ``settle_rate_rad_s`` for ``settle_s``), then move to the
  neutral posture at the plan's ``neutral_speed_fraction`` of the speed limit (slowly: a quick
  unbending can throw the body back over); once there and still again for ``settle_s`` →
  ``watch`` (the ladder starts from its first attempt at the next tip-over). While holding, δ >
  ``upright_rad`` for ``dwell_s``, or no rest within the attempt's ``stall_s``, means the roll
  was not over: back to ``roll``, the gait going on from where it stopped. If the robot tips
  again (δ ≥ ``tipped_rad`` for ``dwell_s``), or has not settled at neutral within ``stall_s``,
  the attempt did not hold: the controller escalates to the next one → ``blend``.

Every target is clipped to the joint limits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from reduced.model.floor import GRAVITY
from reduced.model.kinematics import Kinematics, chord_roll

if TYPE_CHECKING:
    from righting.plan import Attempt, Plan

STATES = ("watch", "blend", "roll", "recover")
REACHED_RAD = 1e-9  # [rad] a target this close to its goal has reached it
ACCEPT_GRAVITY = 0.3  # the accelerometer corrects the up estimate only within ±30 % of g


class Imu(NamedTuple):
    """One IMU reading in the head link's frame.

    Attributes:
        gravity: Gravity (3,) [m/s²] (points down; an accelerometer's reading negated).
        rate: Angular rate (3,) [rad/s].
    """

    gravity: Sequence[float]
    rate: Sequence[float]


class Controller:
    """The righting state machine of a plan (module docstring).

    Attributes:
        state: One of :data:`STATES`.
        gamma: The last unwrapped roll estimate γ [rad] (NaN before the first defined one).
        attempt: Index of the current attempt in the plan's ladder (None in ``watch``).
        attempts_made: Attempts started since the last tip-over was detected.
        events: (t [s], text) of every state change, for logs.
    """

    def __init__(self, plan: Plan) -> None:
        self.plan = plan
        robot = plan.robot
        self.kinematics = Kinematics(
            robot.joint_rotations, robot.joint_translations, robot.joint_axes
        )
        self._dorsal = np.asarray(robot.dorsal_axes, dtype=float)
        self._lateral = np.array([r == "lateral" for r in robot.roles])
        self._index = 2.0 * math.pi * np.asarray(robot.phase_index, dtype=float) / robot.n_lateral
        self._lower = np.asarray(robot.joint_lower, dtype=float)
        self._upper = np.asarray(robot.joint_upper, dtype=float)
        self._speed = plan.speed_fraction * np.asarray(robot.velocity_limit, dtype=float)
        self._neutral = np.clip(np.asarray(plan.neutral, dtype=float), self._lower, self._upper)
        self.state = "watch"
        self.gamma = math.nan
        self.attempt: int | None = None
        self.attempts_made = 0
        self.events: list[tuple[float, str]] = []
        self._up: np.ndarray | None = None
        self._t: float | None = None
        self._target: np.ndarray | None = None
        self._tipped_since: float | None = None
        self._settled_since: float | None = None
        self._dt = plan.tick_s  # [s] this tick's Δt
        self._goal = self._neutral  # blend goal [rad]
        self._psi0, self._d = 0.0, 1  # the attempt's start phase [rad] and direction
        self._t0 = self._best_t = 0.0  # [s] the attempt's start and its last progress
        self._best = math.pi  # [rad] the attempt's best δ
        self._hold: np.ndarray | None = None  # posture held on reaching upright [rad]
        self._psi = 0.0  # [rad] the gait phase now
        self._recover_t = 0.0  # [s] when recover began
        self._above_since: float | None = None  # [s] since when not upright while holding
        self._upright_since: float | None = None  # [s] since when upright while righting

    # ---- the gait ------------------------------------------------------------------------------
    def gait_angles(self, attempt: Attempt, phase: np.ndarray | float) -> np.ndarray:
        """The attempt's joint angles [rad] (len(phase), n) at gait phases ψ [rad]
        (:class:`reduced.gait.Gait`'s equations with the plan's phase indices)."""
        arg = np.atleast_1d(np.asarray(phase, dtype=float))[:, None] + attempt.xi * self._index
        vert = self.plan.robot.vertical_sign * attempt.A_vert
        return np.where(self._lateral, attempt.A_lat * np.sin(arg), vert * np.cos(arg))

    def _start_phase(self, attempt: Attempt, q: np.ndarray, d: int) -> float:
        """ψ0: of the attempt's start phases, the one with the least blend time from the
        posture q plus predicted time to right (phases without a prediction come last). Played
        backwards (d = −1) from −ψ the gait is the mirror image (y → −y) of the forward one
        from ψ — exactly at ξ = 0, with the wave travelling the other way at ξ ≠ 0 — so the
        phases are negated and their predictions kept."""
        phases = d * np.asarray(attempt.start_phases_rad, dtype=float)
        blend = np.max(np.abs(self.gait_angles(attempt, phases) - q) / self._speed, axis=1)
        times = np.array([math.inf if v is None else v for v in attempt.phase_times_s])
        cost = np.where(np.isfinite(times), blend + times, 1e9 + blend)
        return float(phases[int(np.argmin(cost))])

    # ---- estimation ----------------------------------------------------------------------------
    def estimate(self, imu: Imu, joint_angles: np.ndarray, dt: float) -> float:
        """Update the up estimate and the unwrapped γ [rad]; returns δ = |γ| wrapped to
        [0, π] (NaN while γ has never been defined)."""
        g = np.asarray(imu.gravity, dtype=float)
        norm = math.sqrt(g @ g)
        if self._up is not None:  # a world-fixed vector turns by −ω × u in the head frame
            self._up = self._up - np.cross(np.asarray(imu.rate, dtype=float), self._up) * dt
        if abs(norm - GRAVITY) < ACCEPT_GRAVITY * GRAVITY:  # not in free fall or a shock
            up = -g / norm
            if self._up is None:
                self._up = up
            else:
                self._up = self._up + dt / (self.plan.detection.filter_s + dt) * (up - self._up)
        if self._up is None:
            return math.nan
        self._up = self._up / math.sqrt(self._up @ self._up)
        R, p = self.kinematics.placements(joint_angles)
        robot = self.plan.robot
        raw = chord_roll(R, p[robot.head_link], p[robot.tail_link], self._up, self._dorsal)
        if math.isfinite(raw):
            if math.isfinite(self.gamma):
                raw = self.gamma + math.remainder(raw - self.gamma, 2.0 * math.pi)
            self.gamma = raw
        if not math.isfinite(self.gamma):
            return math.nan
        return abs(math.remainder(self.gamma, 2.0 * math.pi))

    # ---- the tick ------------------------------------------------------------------------------
    def step(self, imu: Imu, joint_angles: Sequence[float], t: float) -> np.ndarray | None:
        """One controller tick at time ``t`` [s] (increasing); the joint targets [rad] (n,)
        to command, or ``None`` when the controller leaves the servos alone (upright)."""
        q = np.asarray(joint_angles, dtype=float)
        if q.shape != self._neutral.shape:
            raise ValueError(f"expected {len(self._neutral)} joint angles, got shape {q.shape}")
        dt = self.plan.tick_s if self._t is None else t - self._t
        if dt <= 0:
            raise ValueError(f"time must increase: t = {t} after {self._t}")
        self._t, self._dt = t, dt
        delta = self.estimate(imu, q, dt)
        rate = float(np.linalg.norm(np.asarray(imu.rate, dtype=float)))
        det = self.plan.detection
        tipped = math.isfinite(delta) and delta >= det.tipped_rad
        if tipped:
            self._tipped_since = t if self._tipped_since is None else self._tipped_since
        else:
            self._tipped_since = None
        detected = tipped and t - self._tipped_since >= det.dwell_s
        if self.state == "watch":
            if not detected:
                return None
            self._target = q.copy()
            self.attempts_made = 0
            self._begin(0, q, t, "tipped")
        elif self.state == "recover" and detected:  # fell back: that attempt did not hold
            self._next(q, t, "tipped again")
        upright = math.isfinite(delta) and delta <= det.upright_rad
        if self.state not in ("blend", "roll") or not upright:
            self._upright_since = None
        elif self._upright_since is None:
            self._upright_since = t
        if self._upright_since is not None and t - self._upright_since >= det.confirm_s:
            self._set("recover", t)
            self._hold, self._settled_since, self._recover_t = self._target.copy(), None, t
            self._above_since = None
        return self._command(q, t, delta, rate)

    def _command(self, q: np.ndarray, t: float, delta: float, rate: float) -> np.ndarray | None:
        """The speed-limited targets of the current state (and its transitions)."""
        det = self.plan.detection
        if self.state == "blend":
            target = self._limit(self._goal)
            if np.max(np.abs(target - self._goal)) <= REACHED_RAD:
                self._set("roll", t)
                self._psi, self._t0, self._best_t = self._psi0, t, t
                self._best = delta if math.isfinite(delta) else math.pi
            return target
        attempt = self.plan.attempts[self.attempt]
        if self.state == "roll":
            self._psi += self._d * 2.0 * math.pi / attempt.period_s * self._dt
            target = self._limit(self.gait_angles(attempt, self._psi)[0])
            if math.isfinite(delta) and delta <= self._best - self.plan.progress_rad:
                self._best, self._best_t = delta, t
            if t - self._best_t >= attempt.stall_s or t - self._t0 >= attempt.deadline_s:
                self._next(q, t, "stalled" if t - self._best_t >= attempt.stall_s else "deadline")
            return target
        # recover: hold the posture until still, then to neutral, then still again
        upright = math.isfinite(delta) and delta <= det.upright_rad
        still = upright and rate < det.settle_rate_rad_s
        if not still:
            self._settled_since = None
        elif self._settled_since is None:
            self._settled_since = t
        settled = self._settled_since is not None and t - self._settled_since >= det.settle_s
        late = t - self._recover_t >= attempt.stall_s and not settled  # neither up nor down
        if late and self._hold is None:
            self._next(q, t, "not settling")
            return self._limit(self._goal)
        if self._hold is not None:
            self._above_since = None if upright else (self._above_since or t)
            if late or (self._above_since is not None and t - self._above_since >= det.dwell_s):
                self._set("roll", t, "not settling" if late else "not upright after all")
                self._best_t = t
                return self._limit(self._hold)
            target = self._limit(self._hold)
            if settled:
                self._hold, self._settled_since = None, None
            return target
        target = self._limit(self._neutral, self.plan.neutral_speed_fraction)
        if settled and np.max(np.abs(target - self._neutral)) <= REACHED_RAD:
            self._set("watch", t)
            self.attempt = None
        return target

    def _next(self, q: np.ndarray, t: float, why: str) -> None:
        """Escalate: the next attempt of the ladder (after the last, the first again)."""
        self._begin((self.attempt + 1) % len(self.plan.attempts), q, t, why)

    def _begin(self, index: int, q: np.ndarray, t: float, why: str) -> None:
        """Start attempt ``index``: its direction and start phase, then blend to it."""
        attempt = self.plan.attempts[index]
        self.attempt = index
        self.attempts_made += 1
        det = self.plan.detection
        wrapped = math.remainder(self.gamma, 2.0 * math.pi) if math.isfinite(self.gamma) else 0
        d = 1
        if abs(wrapped) < det.inverted_rad:  # on its side: roll back towards γ = 0
            d = -int(math.copysign(1, wrapped)) * attempt.roll_sign
        if attempt.direction == "reverse":
            d = -d
        self._d = d
        start = self._target if self._target is not None else q
        self._psi0 = self._start_phase(attempt, start, d)
        self._goal = np.clip(self.gait_angles(attempt, self._psi0)[0], self._lower, self._upper)
        self._set("blend", t, f"{why}: attempt {index} ({attempt.strategy}, ξ {attempt.xi:g}, "
                  f"A {attempt.A_lat:.3f} rad, direction {d:+d})")  # fmt: skip

    def _limit(self, goal: np.ndarray, fraction: float = 1.0) -> np.ndarray:
        """Move the last target towards ``goal`` within ``fraction`` of the speed limit;
        clip to the joint limits."""
        step = fraction * self._speed * self._dt
        target = self._target + np.clip(goal - self._target, -step, step)
        self._target = np.clip(target, self._lower, self._upper)
        return self._target.copy()

    def _set(self, state: str, t: float, text: str = "") -> None:
        self.state = state
        self.events.append((t, f"{state}{': ' + text if text else ''}"))
