r"""Exact heights of a body with curved pieces (cylinders, spheres, capsules).

The hull machinery (:mod:`landscape.hull`) works on a body's bounding points; a curved shape
enters it as an inscribed sampling (:mod:`reduced.model.shapes`), whose hull is the *skeleton*: it
says which rest states and passes a body has and roughly where. Every height reported for such
a body is then made exact with the pieces' analytic support functions. In the mirrored frame
of :mod:`landscape.hull` (q = −(p − c), CoM at the origin) each exact bounding point and each
curved piece k (centre c_k, radius r_k, disc normal a_k; a = 0 for a ball, r = 0 for a point)
has the support

.. math:: h_k(u) = u\cdot c_k + r_k\,\lVert P_k u\rVert, \qquad P_k = I - a_k a_k^\top ,

and the body's CoM height is h(u) = max_k h_k(u). Each h_k is the support function of a
convex piece, so its gradient in ℝ³ is the piece's contact point
x_k(u) = c_k + r_k P_k u / ‖P_k u‖.

**Rest states.** From each rest face of the skeleton the body settles by descent of the exact
h (:meth:`Exact.rest`): SLSQP on min t subject to h_k(v) ≤ t, ‖v‖ = 1, inside a trust box of
:data:`STEP` around the current direction, repeated until a step stays inside its box and
lowers h by less than :data:`SETTLED`.
A polygon's flat can hold a body that a round piece rolls off: such a skeleton face is not an
exact rest state, and the body ends in a deeper one, which other faces also reach (one state,
:mod:`landscape.rest` merges them).

**Passes.** A mountain pass is a saddle, a critical point of the max of smooth functions: with
K the pieces that touch the ground there (h_k(u) = h(u) for k ∈ K),

.. math:: \sum_{k\in K} \lambda_k\, x_k(u) = h\,u, \qquad \lambda_k \ge 0,\ \sum \lambda_k = 1,

i.e. the gravity line through the CoM meets the hull of the contact points.
:meth:`Exact.critical` starts from the skeleton's saddle (an edge top) u₀, takes K as the
pieces its support set samples, solves the tangential part of this system and the ties
h_k = h by a trust-region least-squares solve with its exact Jacobian, lets the piece that
rises most above the solution join K until none does, and accepts the solution when weights
found by non-negative least squares make it stationary within :data:`STATIONARY`.

When every piece touching at u₀ is flat there (exact points, and discs seen face on) the
skeleton's face is the exact one.

A straight chain of coaxial cylinders with its CoM on their axis has a whole circle of rest
states of equal height, a neutral family: every skeleton face on it settles where it is at
the same height (to rounding), so they merge into one set (:mod:`landscape.rest`) and the
passes between them cost nothing.

Point arrays are (P, 3): point, coordinate (one shape of the toolkit's (S, P, 3)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TIE = 1e-9  # [m] sampled points this close to the largest are in the support set
FLAT = 1e-9  # a disc with ‖P u‖ below this is seen face on (its contact set is the whole disc)
STATIONARY = 1e-9  # [m] largest residual ‖Σ λ x × u‖ of an accepted critical point
RISE = 1e-10  # [m] a piece this far above the critical height joins the active set
ROUNDS = 8  # active-set updates before a critical point is given up
STEP = 0.2  # trust box of one descent step (up-direction components)
STEPS = 20  # descent steps before the rest search stops (4 rad of travel)
SETTLED = 1e-13  # [m] a descent step inside its box that lowers h less than this: at rest


@dataclass
class Exact:
    """Exact support of one shape: its exact points and curved pieces, mirrored (CoM at 0).

    Attributes:
        centre: Piece centres (F, 3) [m]: the exact points first (radius 0), then the curved
            pieces.
        axis: Disc normals (F, 3), zero rows for points and balls.
        radius: Radii (F,) [m].
        points: The skeleton's points (P, 3) [m], mirrored (the hull's input).
        piece: The piece each skeleton point samples (P,).
    """

    centre: np.ndarray
    axis: np.ndarray
    radius: np.ndarray
    points: np.ndarray
    piece: np.ndarray

    @classmethod
    def of(
        cls,
        points: np.ndarray,
        centre: np.ndarray,
        axis: np.ndarray,
        radius: np.ndarray,
        point_round: np.ndarray,
    ) -> Exact:
        """From one shape's points relative to the CoM (P, 3) [m], its curved pieces' centres
        relative to the CoM (F, 3) [m], axes (F, 3), radii (F,) [m] and the piece each point
        samples (P,) (``-1``: an exact point)."""
        q = -np.asarray(points, dtype=float)
        exact = np.flatnonzero(point_round < 0)
        piece = np.empty(len(q), dtype=int)
        piece[exact] = np.arange(len(exact))
        curved = point_round >= 0
        piece[curved] = len(exact) + point_round[curved]
        return cls(
            np.concatenate([q[exact], -np.asarray(centre, dtype=float)]),
            np.concatenate([np.zeros((len(exact), 3)), np.asarray(axis, dtype=float)]),
            np.concatenate([np.zeros(len(exact)), np.asarray(radius, dtype=float)]),
            q,
            piece,
        )

    def height(self, up: np.ndarray) -> np.ndarray:
        """CoM height h(u) = max_k h_k(u) [m] for unit up directions (..., 3)."""
        return np.max(self._heights(np.asarray(up, dtype=float), slice(None)), axis=-1)

    def _heights(self, u: np.ndarray, k: slice | np.ndarray) -> np.ndarray:
        along = u @ self.axis[k].T
        side = np.sqrt(np.maximum(np.sum(u * u, axis=-1)[..., None] - along * along, 0.0))
        return u @ self.centre[k].T + self.radius[k] * side

    def _contacts(self, u: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """h_k(u) (m,) [m] and contact points x_k(u) (m, 3) [m] of pieces k at a unit u."""
        a = self.axis[k]
        pu = u - (a @ u)[:, None] * a
        norm = np.linalg.norm(pu, axis=1)
        r = self.radius[k]
        x = (
            self.centre[k]
            + np.where(norm > 0, r / np.where(norm > 0, norm, 1.0), 0.0)[:, None] * pu
        )
        return self.centre[k] @ u + r * norm, x

    def support_set(self, up: np.ndarray) -> np.ndarray:
        """The pieces (sorted) whose skeleton points are within :data:`TIE` of the support."""
        s = self.points @ up
        return np.unique(self.piece[s >= s.max() - TIE])

    def _flat(self, u: np.ndarray, k: np.ndarray) -> bool:
        a = self.axis[k]
        side = np.linalg.norm(u - (a @ u)[:, None] * a, axis=1)
        return bool(np.all((self.radius[k] == 0.0) | (side < FLAT)))

    def rest(self, up: np.ndarray) -> tuple[np.ndarray, float]:
        """The exact rest state the body settles in from the skeleton's rest face ``up``: its
        up direction and CoM height [m] (module docstring)."""
        u = np.asarray(up, dtype=float).copy()
        if self._flat(u, self.support_set(u)):
            return u, float(self.height(u))
        h = float(self.height(u))
        for _ in range(STEPS):
            u, inside = self._descend(u)
            h, lower = float(self.height(u)), h
            if inside and lower - h <= SETTLED:
                break
        return u, h

    def _descend(self, u0: np.ndarray) -> tuple[np.ndarray, bool]:
        """The lowest exact height within :data:`STEP` (per component) of ``u0``, by SLSQP on
        min t s.t. h_k(v) ≤ t, ‖v‖ = 1; and whether it lies inside that box."""
        from scipy.optimize import minimize

        every = np.arange(len(self.radius))

        def below(z: np.ndarray) -> np.ndarray:  # t − h_k(v) ≥ 0 (h_k is 1-homogeneous in v)
            return z[3] - self._heights(z[:3], slice(None))

        def below_jac(z: np.ndarray) -> np.ndarray:
            _, x = self._contacts(z[:3] / np.linalg.norm(z[:3]), every)
            return np.column_stack([-x, np.ones(len(x))])

        def sphere(z: np.ndarray) -> np.ndarray:
            return np.array([z[:3] @ z[:3] - 1.0])

        fit = minimize(
            lambda z: z[3],
            np.append(u0, self.height(u0)),
            jac=lambda z: np.array([0.0, 0.0, 0.0, 1.0]),
            bounds=[(c - STEP, c + STEP) for c in u0] + [(None, None)],
            constraints=[
                {"type": "ineq", "fun": below, "jac": below_jac},
                {"type": "eq", "fun": sphere, "jac": lambda z: [np.append(2.0 * z[:3], 0.0)]},
            ],
            method="SLSQP",
            options={"ftol": 1e-15, "maxiter": 200},
        )
        u = fit.x[:3] / np.linalg.norm(fit.x[:3])
        return u, bool(np.all(np.abs(u - u0) < STEP - 1e-9))

    def critical(self, up: np.ndarray) -> tuple[np.ndarray, float] | None:
        """The critical point of h near the skeleton's saddle (an edge top) ``up``: its up
        direction and height [m], or ``None`` when none is found (module docstring)."""
        u0 = np.asarray(up, dtype=float)
        active = self.support_set(u0)
        if self._flat(u0, active):
            return u0.copy(), float(self.height(u0))
        for _ in range(ROUNDS):
            u, h = self._solve(u0, active)
            above = self._heights(u, slice(None)) - h
            if above.max() > RISE:  # the piece that rises most touches first: it joins
                active = np.union1d(active, [int(np.argmax(above))])
                continue
            touching = active[self._contacts(u, active)[0] >= h - TIE]
            weights, residual = self._weights(u, touching)
            if residual <= STATIONARY:
                return u, h
            if np.all(weights > 0):
                return None
            active = touching[weights > 0]
        return None

    def _solve(self, u0: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, float]:
        """Least squares on z = (s₁, s₂, λ₁ … λ_{m−1}, h), u = (u₀ + s₁e₁ + s₂e₂)/‖·‖,
        λ_m = 1 − Σ λ: residuals (Σ λ x) × u and h_k − h, with their exact Jacobian."""
        from scipy.optimize import least_squares

        e1 = np.cross(u0, [1.0, 0.0, 0.0] if abs(u0[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        basis = np.column_stack([e1, np.cross(u0, e1)])  # (3, 2) tangent at u0
        c, a, r = self.centre[active], self.axis[active], self.radius[active]
        m = len(active)

        def state(z: np.ndarray) -> tuple[np.ndarray, ...]:
            v = u0 + basis @ z[:2]
            norm = np.linalg.norm(v)
            u = v / norm
            lam = np.append(z[2 : 1 + m], 1.0 - np.sum(z[2 : 1 + m]))
            pu = u - (a @ u)[:, None] * a
            side = np.linalg.norm(pu, axis=1)
            w = pu / np.where(side > 0, side, 1.0)[:, None]
            x = c + r[:, None] * w
            return u, norm, lam, side, w, x

        def residual(z: np.ndarray) -> np.ndarray:
            u, _, lam, side, _, x = state(z)
            return np.concatenate([np.cross(lam @ x, u), c @ u + r * side - z[-1]])

        def jacobian(z: np.ndarray) -> np.ndarray:
            u, norm, lam, side, w, x = state(z)
            du = (basis - np.outer(u, u @ basis)) / norm  # (3, 2)
            proj = np.eye(3)[None] - a[:, :, None] * a[:, None, :]
            dx = r[:, None, None] * (proj - w[:, :, None] * w[:, None, :])
            dx /= np.where(side > 0, side, 1.0)[:, None, None]
            g = lam @ x
            dg_du = np.einsum("k,kij->ij", lam, dx)
            jac = np.zeros((3 + m, 2 + m))
            jac[:3, :2] = (_skew(g) - _skew(u) @ dg_du) @ du
            jac[:3, 2 : 1 + m] = -_skew(u) @ (x[:-1] - x[-1]).T
            jac[3:, :2] = x @ du
            jac[3:, -1] = -1.0
            return jac

        z0 = np.concatenate([[0.0, 0.0], np.full(m - 1, 1.0 / m), [self.height(u0)]])
        fit = least_squares(
            residual, z0, jac=jacobian, method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15
        )
        u = state(fit.x)[0]
        return u, float(np.max(self._contacts(u, active)[0]))

    def _weights(self, u: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, float]:
        """Non-negative weights (summing to 1) of the contact points that best put their
        combination on the gravity line, and the distance left [m]."""
        from scipy.optimize import nnls

        _, x = self._contacts(u, active)
        scale = 1e3 * (1.0 + float(np.max(np.abs(x))))  # the sum to 1 all but exact
        A = np.vstack([np.cross(x, u).T, np.full(len(active), scale)])
        weights, _ = nnls(A, np.array([0.0, 0.0, 0.0, scale]))
        return weights, float(np.linalg.norm(np.cross(weights @ x, u)))


def _skew(v: np.ndarray) -> np.ndarray:
    """The matrix of v × · ."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
