r"""Mountain-pass barriers of one shape, for the straight body and along a gait.

Rest states and their kinds (upright, inverted, side, end) are those of :mod:`landscape.rest`.

**Barrier.** The mountain pass from the inverted basin to the upright basin,

.. math:: B = \min_{\text{paths } u(s)}\ \max_s\, U(u(s)) \;-\; U_\text{start},

computed exactly as the minimax path of the hull's face graph (:mod:`landscape.hull`), from
the *start* to the nearest (lowest-saddle) ``upright`` rest state. The start is the deepest
``inverted`` rest state; a curled shape may have none while it still holds the body far from
upright in a ``side`` state, and then the start is the side state nearest inverted (largest
|γ|). When every lying rest state is upright the barrier is 0 (nothing holds the body away
from upright); when the shape has no upright rest state it is +∞ (it cannot rest upright).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from landscape.energy import Shapes
from landscape.exact import Exact
from landscape.hull import HullGraph, hull_graph, hull_graphs
from landscape.rest import Frame, RestState, rest_states
from reduced.errors import InvalidValue
from reduced.gait import GaitLike
from reduced.model.floor import GRAVITY
from reduced.model.robot import RobotModel

ARC_SAMPLES = 24  # samples per tipping edge of a drawn barrier path
PATH_TOL = 1e-12  # [m] slack on the level when tracing a minimax path
TIE_J = 1e-12  # [J] barriers this close are a tie (the first phase of a tie is reported)


@dataclass
class Barrier:
    """The mountain pass from the inverted basin of one shape to its upright basin.

    Attributes:
        barrier_J: Saddle energy minus the start's energy [J] (0 or +∞, see module).
        start: The start rest state (``None`` when every lying rest state is upright).
        target: The upright rest state reached over the lowest saddle (``None`` if none).
        saddle_J: Energy at the saddle [J] (NaN without start or target).
        saddle_m: CoM height at the saddle [m] (NaN without start or target).
        saddle_up: Up direction at the saddle, head frame (3,), NaN without start or target.
        graph_level_m: Level of the minimax path on the hull graph [m]: the saddle height, or
            for a body with curved pieces its skeleton's (NaN without start or target).
    """

    barrier_J: float  # noqa: N815
    start: RestState | None
    target: RestState | None
    saddle_J: float = math.nan  # noqa: N815
    saddle_m: float = math.nan
    saddle_up: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    graph_level_m: float = math.nan

    @property
    def lift_m(self) -> float:
        """The barrier as a CoM lift [m] (barrier / m g)."""
        if self.start is None:
            return 0.0
        return self.saddle_m - self.start.height_m


def _slerp(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    omega = math.acos(max(-1.0, min(1.0, float(a @ b))))
    if omega < 1e-12:
        return np.repeat(a[None], n, axis=0)
    s = np.linspace(0.0, 1.0, n)[:, None]
    return (np.sin((1.0 - s) * omega) * a + np.sin(s * omega) * b) / math.sin(omega)


def mountain_pass(graph: HullGraph, start: int, targets: list[int]) -> tuple[float, int, int]:
    """Exact minimax from face ``start`` to the nearest of ``targets`` over the face graph.

    Kruskal's union–find over the tipping edges in increasing height, stopped as soon as the
    start's component holds a target (compiled: :func:`landscape.hull_kernels.minimax_pass`).

    Returns:
        The saddle height [m], the saddle edge's index (−1 when start is a target) and the
        target face reached.
    """
    from landscape.hull_kernels import minimax_pass

    if start in targets:
        return float(graph.heights[start]), -1, start
    level, edge, reached = minimax_pass(
        graph.n_faces, graph.edges, graph.edge_height, start, np.asarray(targets, dtype=np.int64)
    )
    return float(level), int(edge), int(reached)


def pass_path(
    graph: HullGraph, start: int, target: int, level: float
) -> tuple[list[int], list[int]]:
    """Faces and crossed edges of a path from ``start`` to ``target`` never above ``level`` [m].

    Breadth-first over the edges no higher than ``level`` (plus :data:`PATH_TOL`); with the
    mountain-pass level this is a minimax path.
    """
    ok = np.flatnonzero(graph.edge_height <= level + PATH_TOL)
    links: dict[int, list[tuple[int, int]]] = {}
    for e in ok.tolist():
        a, b = graph.edges[e].tolist()
        links.setdefault(a, []).append((b, e))
        links.setdefault(b, []).append((a, e))
    came: dict[int, tuple[int, int]] = {start: (-1, -1)}
    queue = [start]
    for node in queue:
        if node == target:
            break
        for nxt, e in links.get(node, []):
            if nxt not in came:
                came[nxt] = (node, e)
                queue.append(nxt)
    faces, edges, node = [target], [], target
    while came[node][0] >= 0:
        node, e = came[node]
        faces.append(node)
        edges.append(e)
    return faces[::-1], edges[::-1]


def shape_barrier(graph: HullGraph, states: list[RestState], mass: float) -> Barrier:
    """The barrier from the inverted basin to upright (definitions in the module docstring)."""
    inverted = [s for s in states if s.kind == "inverted"]
    sides = [s for s in states if s.kind == "side"]
    upright = [s for s in states if s.kind == "upright"]
    if inverted:
        start = inverted[0]  # states are sorted by energy: the deepest inverted state
    elif sides:
        start = max(sides, key=lambda s: (abs(s.roll_rad), -s.energy_J))
    else:
        return Barrier(0.0, None, upright[0] if upright else None)
    if not upright:
        return Barrier(math.inf, start, None)
    level, top, reached = mountain_pass(graph, start.face, [f for s in upright for f in s.faces])
    target = next(s for s in upright if reached in s.faces)
    if target.face != reached:  # a merged set: the path ends at the face the pass reaches
        up = target.up if graph.exact is not None else graph.normals[reached].copy()
        target = replace(target, face=reached, up=up)
    mg = mass * GRAVITY
    saddle_up, saddle = (graph.edge_top[top] if top >= 0 else start.up), level
    if graph.exact is not None:
        saddle_up, saddle = _exact_saddle(graph, top, start, reached, level)
    return Barrier(
        mg * saddle - start.energy_J, start, target, mg * saddle, saddle, saddle_up.copy(), level
    )


def _exact_saddle(
    graph: HullGraph, top: int, start: RestState, reached: int, level: float
) -> tuple[np.ndarray, float]:
    """The exact pass at the skeleton's saddle edge ``top`` (the start itself when −1); when
    no critical point is found there, the highest exact point along the skeleton's minimax path
    from ``start`` to face ``reached`` (skeleton level ``level`` [m]): a path's highest point
    bounds the pass from above."""
    if top < 0:
        return start.up, start.height_m
    found = graph.exact.critical(graph.edge_top[top])
    if found is not None:
        return found
    faces, edges = pass_path(graph, start.face, reached, level)
    ups = _path_ups(graph, start.up, faces, edges, ARC_SAMPLES)
    heights = graph.height(ups)
    i = int(np.argmax(heights))
    return ups[i], float(heights[i])


def _path_ups(
    graph: HullGraph, start_up: np.ndarray, faces: list[int], edges: list[int], samples: int
) -> np.ndarray:
    """Up directions along faces joined by edges, each edge drawn as its great-circle arc
    from one face normal through the edge's highest direction to the next face normal."""
    arcs = [start_up[None]]
    for a, b, e in zip(faces[:-1], faces[1:], edges, strict=True):
        top = graph.edge_top[e]
        arcs.append(_slerp(graph.normals[a], top, samples // 2))
        arcs.append(_slerp(top, graph.normals[b], samples // 2))
    return np.concatenate(arcs)


def barrier_path(graph: HullGraph, barrier: Barrier, samples: int = ARC_SAMPLES) -> np.ndarray:
    """Up directions (N, 3) along a minimax path of ``barrier``, ``samples`` per crossed edge.

    Each tipping edge is drawn as its great-circle arc from one face normal through the edge's
    highest direction to the next face normal.
    """
    if barrier.start is None or barrier.target is None:
        return np.zeros((0, 3))
    faces, edges = pass_path(graph, barrier.start.face, barrier.target.face, barrier.graph_level_m)
    return _path_ups(graph, barrier.start.up, faces, edges, samples)


@dataclass
class ShapeAnalysis:
    """Hull graph, rest states and barrier out of the inverted basin of one frozen shape.

    Attributes:
        graph: The hull's face graph.
        frame: Roll frame x_B, y_B, z_B in the head frame.
        mass: Total mass [kg].
        states: Rest states, lowest energy first.
        barrier: The mountain pass out of the inverted basin.
    """

    graph: HullGraph
    frame: Frame
    mass: float
    states: list[RestState]
    barrier: Barrier


def _analysis(graph: HullGraph, frame: Frame, mass: float) -> ShapeAnalysis:
    states = rest_states(graph, frame, mass)
    return ShapeAnalysis(graph, frame, mass, states, shape_barrier(graph, states, mass))


def _with_exact(graph: HullGraph, shapes: Shapes, index: int) -> HullGraph:
    if shapes.rounds is None:
        return graph
    centre, axis, radius, point_round = shapes.rounds
    exact = Exact.of(shapes.points[index], centre[index], axis[index], radius, point_round)
    return replace(graph, exact=exact)


def analyse(shapes: Shapes, index: int = 0) -> ShapeAnalysis:
    """Analyse shape ``index`` of a batch of shapes."""
    frame = tuple(v[index] for v in shapes.frame)
    graph = _with_exact(hull_graph(shapes.points[index]), shapes, index)
    return _analysis(graph, frame, shapes.mass)


def analyse_all(shapes: Shapes) -> list[ShapeAnalysis]:
    """Analyse every shape of a batch (the hull post-processing vectorised over all of them)."""
    graphs = hull_graphs(shapes.points)
    return [
        _analysis(_with_exact(g, shapes, s), tuple(v[s] for v in shapes.frame), shapes.mass)
        for s, g in enumerate(graphs)
    ]


def straight(model: RobotModel) -> ShapeAnalysis:
    """Analysis of the straight body (all joint angles zero)."""
    return analyse(Shapes.from_angles(model, np.zeros((1, model.n_joints))))


@dataclass
class GaitBarriers:
    """The barrier out of the inverted basin along one gait cycle.

    Attributes:
        phase: Gait phases ωt [rad], (M,), uniform over [0, 2π).
        barrier_J: Barrier at each phase (M,) [J].
        inverted_J: Energy of the start rest state at each phase (M,) [J], NaN when there
            is none (every lying rest state upright).
    """

    phase: np.ndarray
    barrier_J: np.ndarray  # noqa: N815
    inverted_J: np.ndarray  # noqa: N815

    @classmethod
    def from_analyses(cls, phase: np.ndarray, analyses: list[ShapeAnalysis]) -> GaitBarriers:
        """Collect the barriers of analyses made at ``phase`` [rad]."""
        barrier = np.array([a.barrier.barrier_J for a in analyses])
        inverted = np.array(
            [a.barrier.start.energy_J if a.barrier.start else np.nan for a in analyses]
        )
        return cls(np.asarray(phase, dtype=float), barrier, inverted)

    @property
    def min_barrier_J(self) -> float:  # noqa: N802
        """Smallest barrier over the cycle [J]."""
        return float(np.min(self.barrier_J))

    @property
    def min_phase_rad(self) -> float:
        """Phase ωt where the barrier is smallest [rad]: the first phase within
        :data:`TIE_J` of the smallest (mirror-symmetric phases tie up to rounding)."""
        low = self.barrier_J <= np.min(self.barrier_J) + TIE_J
        return float(self.phase[int(np.argmax(low))])


def gait_phases(phases: int) -> np.ndarray:
    """``phases`` uniform gait phases over one cycle, [0, 2π) [rad]."""
    return 2.0 * math.pi * np.arange(phases) / phases


def gait_barriers(model: RobotModel, gait: GaitLike, phases: int = 64) -> GaitBarriers:
    """Barrier out of the inverted basin versus gait phase over one cycle."""
    if isinstance(phases, bool) or not isinstance(phases, int) or phases < 1:
        raise InvalidValue("phases", phases, "must be an integer ≥ 1")
    phase = gait_phases(phases)
    return GaitBarriers.from_analyses(phase, gait_analyses(model, gait, phase))


def gait_analyses(model: RobotModel, gait: GaitLike, phase: np.ndarray) -> list[ShapeAnalysis]:
    """Analyses of the gait's shapes at phases ωt [rad]."""
    return analyse_all(Shapes.from_angles(model, gait.angles_at_phase(phase, model.roles)))
