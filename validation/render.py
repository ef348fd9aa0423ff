"""Headless pictures of a trial: the robot's boxes drawn with Pillow, a camera that follows it.

:class:`GifRecorder` is an observer for :meth:`validation.sim.Simulator.trial`. Every
:attr:`GifRecorder.every` physics steps it stores where each visual box of the loaded URDF is
(PyBullet's own visual shapes in the URDF link frames of :meth:`validation.state.SimState.frames`)
and the body roll γ (reduced.model.roll); :meth:`GifRecorder.save` then draws the frames, with a
progress bar, and writes an animated GIF that plays in real time.

Pictures. Each link's first visual (its module box) is coloured head → tail along viridis;
its further visuals (the leg bars) in :data:`LEG_COLOUR`. Faces are flat-shaded by a fixed
light and drawn far to near (painter's order) over a floor with a 10 cm grid; the camera is at
a fixed distance, yaw and pitch from the body's CoM. An overlay gives the gait time t [s], the
gait phase ωt [rad] (ω = 2π/T), the roll γ [rad] and the net rightings so far.

Speed. Frames are sampled every k = round(1 / (FRAME_RATE · Δt)) physics steps (k = 24 at
240 Hz: :data:`FRAME_RATE` = 10 frames per simulated second, 100 ms each in the GIF, so it
plays in real time). Boxes are drawn straight into a palette image (no colour quantisation),
which keeps ``validate run --gif`` within 2× the same run without it; ``benchmarks/gif.py``
measures the ratio.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from reduced.cli.progress import progress_bar
from reduced.errors import InvalidValue
from reduced.model.roll import roll_angles, unwrap_roll
from reduced.protocol import count_rolls

FRAME_RATE = 10.0  # [frames per simulated second]: 100 ms, a whole number of GIF centiseconds
WIDTH, HEIGHT = 640, 480  # [px] default image size
CAMERA_DISTANCE = 0.75  # [m]
CAMERA_YAW = 35.0  # [deg] PyBullet's camera yaw
CAMERA_PITCH = -30.0  # [deg]
FIELD_OF_VIEW = 45.0  # [deg] vertical
NEAR = 0.05  # [m] nearest drawn depth
GRID_TILE = 0.1  # [m] floor grid spacing
GRID_EXTENT = 3.0  # [m] grid half-width around the body
LIGHT = np.array([0.35, 0.25, 1.0]) / np.linalg.norm([0.35, 0.25, 1.0])  # towards the light
SHADES = 6  # brightness levels per colour
# viridis at 0, 1/4, 1/2, 3/4, 1 (matplotlib's table; importing matplotlib costs 0.4 s)
VIRIDIS = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]])
LEG_COLOUR = (230, 85, 13)  # orange: not in viridis
MAX_LINK_COLOURS = 32  # longer chains share colours between neighbours
FLOOR, GRID, TEXT, PANEL = 0, 1, 2, 3  # palette slots before the shaded colours
_FIXED = [(222, 222, 216), (190, 190, 184), (20, 20, 20), (250, 250, 250)]
_GEOM_BOX, _GEOM_SPHERE, _GEOM_CYLINDER, _GEOM_CAPSULE = 3, 2, 4, 7  # PyBullet geometry types
_CORNERS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) / 2.0
_FACES = np.array(
    [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
)
_NORMALS = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]], float)


def link_colours(n_links: int) -> np.ndarray:
    """RGB colours of the module boxes along viridis, head (violet) → tail (yellow), (n, 3)."""
    x = np.linspace(0.0, 1.0, n_links) if n_links > 1 else np.zeros(1)
    anchors = np.linspace(0.0, 1.0, len(VIRIDIS))
    rgb = [np.interp(x, anchors, VIRIDIS[:, c]) for c in range(3)]
    return np.round(np.stack(rgb, axis=1)).astype(np.uint8)


def _palette(colours: np.ndarray) -> list[int]:
    """The GIF palette: the fixed slots, then each colour at :data:`SHADES` brightnesses."""
    shades = np.linspace(0.45, 1.0, SHADES)
    rows = [np.array(c, float) for c in _FIXED]
    rows += [np.asarray(c, float) * s for c in colours for s in shades]
    flat = np.clip(np.round(np.array(rows)), 0, 255).astype(int).ravel().tolist()
    return flat + [0] * (768 - len(flat))


def _box_size(geometry: int, dimensions: tuple[float, float, float]) -> tuple[float, ...]:
    """Edge lengths [m] of a visual drawn as a box (round shapes: their bounding box)."""
    if geometry == _GEOM_BOX:
        return tuple(dimensions)
    if geometry == _GEOM_SPHERE:
        return (2 * dimensions[0],) * 3
    if geometry in (_GEOM_CYLINDER, _GEOM_CAPSULE):
        length, radius = dimensions[0], dimensions[1]
        return (2 * radius, 2 * radius, length + (2 * radius if geometry == _GEOM_CAPSULE else 0))
    raise InvalidValue(
        "--gif",
        f"visual geometry type {geometry}",
        "draws boxes, spheres, cylinders and capsules only (not meshes)",
    )


def _font_file() -> Path:
    """DejaVu Sans from matplotlib's data (it has ω and γ; matplotlib itself is not imported)."""
    import importlib.util

    spec = importlib.util.find_spec("matplotlib")
    return Path(spec.origin).parent / "mpl-data" / "fonts" / "ttf" / "DejaVuSans.ttf"


def _clip_to_box(lines: np.ndarray, width: int, height: int) -> np.ndarray:
    """Segments (L, 2, 2) [px] cut to the image rectangle (Liang–Barsky); outside ones dropped.

    Pillow rasterises a line over its whole length, on the image or not.
    """
    p0, d = lines[:, 0], lines[:, 1] - lines[:, 0]
    lo, hi = np.zeros(len(lines)), np.ones(len(lines))
    for axis, size in ((0, width), (1, height)):
        for sign, bound in ((-1.0, 0.0), (1.0, size - 1.0)):
            q = sign * (bound - p0[:, axis])  # ≥ 0 inside this edge
            r = sign * d[:, axis]
            with np.errstate(divide="ignore", invalid="ignore"):
                s = q / r
            parallel = r == 0
            lo = np.where(~parallel & (r < 0), np.maximum(lo, s), lo)
            hi = np.where(~parallel & (r > 0), np.minimum(hi, s), hi)
            hi = np.where(parallel & (q < 0), -1.0, hi)
    keep = lo < hi
    p0, d, lo, hi = p0[keep], d[keep], lo[keep], hi[keep]
    return np.stack([p0 + lo[:, None] * d, p0 + hi[:, None] * d], axis=1)


class GifRecorder:
    """Collects box poses during a trial; :meth:`save` draws the frames and writes the GIF.

    Args:
        timestep: The simulation's physics step [s] (frames every round(1/(FRAME_RATE·Δt))
            steps).
        period: Gait period T [s] (for ωt in the overlay).
        width: Image width [px].
        height: Image height [px].
        cycles: Gait cycles of the trial (for the rightings count in the overlay).
    """

    def __init__(
        self,
        timestep: float,
        period: float,
        width: int = WIDTH,
        height: int = HEIGHT,
        cycles: float = 1.0,
    ) -> None:
        if width < 16 or height < 16:
            raise InvalidValue("image size", (width, height), "must be at least 16 × 16 px")
        self.every = max(1, round(1.0 / (FRAME_RATE * timestep)))
        self.frame_time = self.every * timestep  # [s] simulated time between frames
        self.period, self.cycles = period, cycles
        self.width, self.height = width, height
        self.times: list[float] = []
        self.gammas: list[float] = []
        self.views: list[np.ndarray] = []
        self.boxes: list[tuple[np.ndarray, np.ndarray]] = []  # world centres (B, 3), R (B, 3, 3)
        self._shapes: tuple | None = None
        self._font: object | None = None  # PIL.ImageFont, loaded on the first frame

    def _read_shapes(self, sim: object) -> None:
        """Each visual's link, local pose, size and colour slot (from the loaded body)."""
        p, cid, n = sim.p, sim.client, sim.model.n_links
        data = p.getVisualShapeData(sim.body, physicsClientId=cid)
        links = np.array([d[1] + 1 for d in data])  # URDF frame index (0 = head)
        first = np.r_[True, links[1:] != links[:-1]]  # a link's first visual: its module
        m = min(n, MAX_LINK_COLOURS)
        slot = np.where(first, np.round(links * (m - 1) / max(1, n - 1)), m).astype(int)
        self.palette = _palette(np.vstack([link_colours(m), np.uint8([LEG_COLOUR])]))
        sizes = np.array([_box_size(d[2], d[3]) for d in data])
        local_p = np.array([d[5] for d in data])
        local_r = np.array([np.reshape(p.getMatrixFromQuaternion(d[6]), (3, 3)) for d in data])
        self._shapes = (links, local_p, local_r, sizes, slot)

    def __call__(self, sim: object, t: float) -> None:
        """Store the boxes, γ and camera of ``sim`` (a Simulator) at gait time t [s]."""
        if self._shapes is None:
            self._read_shapes(sim)
        links, local_p, local_r, _, _ = self._shapes
        R, o, coms = sim.state.frames()
        centres = o[links] + np.einsum("bij,bj->bi", R[links], local_p)
        self.boxes.append((centres, R[links] @ local_r))
        gamma, _ = roll_angles(R, o[0], o[-1])
        self.gammas.append(float(gamma))
        com = sim.model.link_masses @ coms / sim.model.total_mass
        view = sim.p.computeViewMatrixFromYawPitchRoll(
            com.tolist(),
            CAMERA_DISTANCE,
            CAMERA_YAW,
            CAMERA_PITCH,
            0.0,
            2,
            physicsClientId=sim.client,
        )
        self.views.append(np.reshape(view, (4, 4)).T)  # PyBullet's matrices are column-major
        self.times.append(float(t))

    # ---- drawing -----------------------------------------------------------------------------
    def _projection(self) -> np.ndarray:
        """OpenGL perspective matrix of the camera (4, 4)."""
        f = 1.0 / math.tan(math.radians(FIELD_OF_VIEW) / 2)
        far = 10.0 * CAMERA_DISTANCE
        proj = np.zeros((4, 4))
        proj[0, 0], proj[1, 1] = f * self.height / self.width, f
        proj[2, 2], proj[2, 3] = (far + NEAR) / (NEAR - far), 2 * far * NEAR / (NEAR - far)
        proj[3, 2] = -1.0
        return proj

    def _pixels(self, view: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Image coordinates [px] (..., 2) and depths in front of the camera [m] (...)."""
        h = np.concatenate([points, np.ones((*points.shape[:-1], 1))], axis=-1)
        eye = h @ view.T
        clip = eye @ self._projection().T
        w = np.where(np.abs(clip[..., 3]) > 1e-9, clip[..., 3], 1e-9)
        x = (clip[..., 0] / w + 1.0) * 0.5 * self.width
        y = (1.0 - clip[..., 1] / w) * 0.5 * self.height
        return np.stack([x, y], axis=-1), -eye[..., 2]

    def _floor_lines(self, view: np.ndarray, target: np.ndarray) -> list[tuple[float, ...]]:
        """Grid lines on the floor z = 0 as pixel segments, clipped at the near depth."""
        cx, cy = np.round(target[:2] / GRID_TILE) * GRID_TILE
        ticks = np.arange(-GRID_EXTENT, GRID_EXTENT + 1e-9, GRID_TILE)
        ends = [((cx + s, cy - GRID_EXTENT), (cx + s, cy + GRID_EXTENT)) for s in ticks]
        ends += [((cx - GRID_EXTENT, cy + s), (cx + GRID_EXTENT, cy + s)) for s in ticks]
        seg = np.array([[[*a, 0.0], [*b, 0.0]] for a, b in ends])  # (L, 2, 3)
        _, depth = self._pixels(view, seg)
        keep = (depth > NEAR).any(axis=1)
        seg, depth = seg[keep], depth[keep]
        # move the end behind the near depth onto it
        d0, d1 = depth[:, 0], depth[:, 1]
        s = np.clip((NEAR - d0) / np.where(d1 != d0, d1 - d0, 1.0), 0.0, 1.0)
        a = np.where(
            (d0 < NEAR)[:, None], seg[:, 0] + s[:, None] * (seg[:, 1] - seg[:, 0]), seg[:, 0]
        )
        s = np.clip((NEAR - d1) / np.where(d0 != d1, d0 - d1, 1.0), 0.0, 1.0)
        b = np.where(
            (d1 < NEAR)[:, None], seg[:, 1] + s[:, None] * (seg[:, 0] - seg[:, 1]), seg[:, 1]
        )
        px, _ = self._pixels(view, np.stack([a, b], axis=1))
        return [tuple(line.ravel()) for line in _clip_to_box(px, self.width, self.height)]

    def overlay(self, i: int) -> str:
        """The overlay text of frame ``i``: t [s], ωt [rad], γ [rad] and rightings so far.

        γ is unwrapped over the frames; the rightings are reduced.protocol.count_rolls of the
        frames' γ up to frame ``i`` (the trial's own count uses its denser samples).
        """
        t = self.times[i]
        gamma = unwrap_roll(np.array(self.gammas[: i + 1]))
        rightings = count_rolls(gamma, self.cycles).rightings if np.isfinite(gamma).all() else 0
        return (
            f"t = {t:5.2f} s   ωt = {2 * math.pi * t / self.period:5.2f} rad   "
            f"γ = {gamma[-1]:+5.2f} rad   rightings {rightings:+d}"
        )

    def frame(self, i: int, text: bool = True) -> object:
        """Frame ``i`` as a palette ``PIL.Image`` (with the overlay unless ``text`` is off)."""
        from PIL import Image, ImageDraw

        _, _, _, sizes, slot = self._shapes
        image = Image.new("P", (self.width, self.height), FLOOR)
        image.putpalette(self.palette)
        draw = ImageDraw.Draw(image)
        view = self.views[i]
        camera = np.linalg.inv(view)  # world ← camera: column 3 the eye, column 2 backwards
        eye = camera[:3, 3]
        for line in self._floor_lines(view, eye - CAMERA_DISTANCE * camera[:3, 2]):
            draw.line(line, fill=GRID, width=1)
        centres, rotations = self.boxes[i]
        corners = centres[:, None, :] + np.einsum(
            "bij,bkj->bki", rotations, _CORNERS * sizes[:, None, :]
        )
        faces = corners[:, _FACES]  # (B, 6, 4, 3)
        normals = np.einsum("bij,fj->bfi", rotations, _NORMALS)  # (B, 6, 3)
        px, depth = self._pixels(view, faces)
        shown = np.einsum("bfi,bfi->bf", normals, eye - faces.mean(axis=2)) > 0
        shown &= (depth > NEAR).all(axis=2)
        level = np.minimum((np.clip(normals @ LIGHT, 0.0, 1.0) * SHADES).astype(int), SHADES - 1)
        darkest = len(_FIXED) + slot[:, None] * SHADES + np.zeros((1, 6), int)  # (B, 6)
        order = np.argsort(-depth.mean(axis=2)[shown])  # far to near
        polys = px[shown][order].reshape(-1, 8).tolist()
        fills = (darkest + level)[shown][order].tolist()
        edges = darkest[shown][order].tolist()
        for poly, fill, edge in zip(polys, fills, edges, strict=True):
            draw.polygon(poly, fill=fill, outline=edge)
        if text:
            self._draw_overlay(draw, self.overlay(i))
        return image

    def _draw_overlay(self, draw: object, text: str) -> None:
        """The overlay text on a light panel at the top left."""
        if self._font is None:
            from PIL import ImageFont

            self._font = ImageFont.truetype(str(_font_file()), max(10, self.height // 30))
        margin = self._font.size // 2  # [px]
        left, top, right, bottom = draw.textbbox((margin, margin), text, font=self._font)
        pad = self._font.size // 3
        draw.rectangle((left - pad, top - pad, right + pad, bottom + pad), fill=PANEL)
        draw.text((margin, margin), text, fill=TEXT, font=self._font)

    def save(self, path: str | Path, quiet: bool = False) -> Path:
        """Draw the frames (progress bar on stderr) and write the GIF at real-time speed.

        Returns:
            The path written.
        """
        from PIL import Image

        if not self.times:
            raise InvalidValue("GIF", str(path), "no frame was recorded")
        path = Path(path)
        images: list[Image.Image] = []
        with progress_bar(len(self.times), "GIF", quiet, unit="frame") as bar:
            for i in range(len(self.times)):
                images.append(self.frame(i))
                bar.update(1)
        duration = max(20, 10 * round(100.0 * self.frame_time))  # [ms], GIF counts 10 ms units
        images[0].save(
            path,
            save_all=True,
            append_images=images[1:],
            duration=duration,
            loop=0,
            optimize=False,
        )
        return path
