r"""The servos' mechanical work and peak torque over a trial, summed every physics step.

.. math:: W = \sum_k \Delta t \sum_j \left|\tau_{j,k}\,\dot q_{j,k}\right|

τ_{j,k} is the motor torque PyBullet applied to joint j in physics step k (the
``appliedJointMotorTorque`` of ``getJointStates``) and q̇_{j,k} the joint's velocity at the end
of that step, the one its semi-implicit integration moves the joint with (Δq = q̇ Δt): τ q̇ Δt
is the work the motor did on the joint in that step. The absolute value is taken per joint and
step: a servo spends energy on braking too (no regeneration), so W is what the servos pay
mechanically, and it is at least any potential energy they give the body.
"""

from __future__ import annotations


class ServoMeter:
    """Work [J] and peak |torque| [N·m] of a body's servos, summed over the steps it is called.

    Call it once after every physics step of the span to be measured.

    Attributes:
        work: Work so far [J].
        peak: Largest |τ_j| so far over the joints and steps [N·m].
    """

    def __init__(self, p: object, client: int, body: int, joints: list[int], timestep: float):
        self.work = 0.0  # [J]
        self.peak = 0.0  # [N·m]
        self._dt = float(timestep)  # [s]
        self._read = lambda: p.getJointStates(body, joints, physicsClientId=client)

    def __call__(self) -> None:
        """Add the step just taken."""
        states = self._read()
        # (position, velocity, reaction wrench, applied motor torque) per joint
        self.work += self._dt * sum(abs(s[1] * s[3]) for s in states)
        self.peak = max(self.peak, max(abs(s[3]) for s in states))
