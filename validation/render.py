"""Headless pictures of a trial: PyBullet's TinyRenderer, a camera that follows the body.

:class:`GifRecorder` is an observer for :meth:`validation.sim.Simulator.trial`: every
``every`` physics steps it renders a frame with the camera aimed at the robot's CoM, at a fixed
distance, yaw and pitch, and :meth:`GifRecorder.save` writes the frames as an animated GIF
(Pillow, which matplotlib depends on) that plays in real time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reduced.errors import InvalidValue

FRAME_RATE = 20.0  # [frames per simulated second]: 50 ms, a whole number of GIF centiseconds
CAMERA_DISTANCE = 0.75  # [m]
CAMERA_YAW = 35.0  # [deg] PyBullet's camera yaw
CAMERA_PITCH = -30.0  # [deg]
FIELD_OF_VIEW = 45.0  # [deg]


class GifRecorder:
    """Collects rendered frames during a trial; ``save`` writes the GIF.

    Args:
        timestep: The simulation's physics step [s] (to render :data:`FRAME_RATE` frames per
            simulated second).
        width: Image width [px].
        height: Image height [px].
    """

    def __init__(self, timestep: float, width: int = 320, height: int = 240) -> None:
        if width < 16 or height < 16:
            raise InvalidValue("image size", (width, height), "must be at least 16 × 16 px")
        self.every = max(1, round(1.0 / (FRAME_RATE * timestep)))
        self.frame_time = self.every * timestep  # [s] simulated time between frames
        self.width, self.height = width, height
        self.frames: list[np.ndarray] = []
        self.times: list[float] = []

    def __call__(self, sim: object, t: float) -> None:
        """Render one frame of ``sim`` (a :class:`~validation.sim.Simulator`) at time t [s]."""
        p, cid = sim.p, sim.client
        target = sim.state.com().tolist()
        view = p.computeViewMatrixFromYawPitchRoll(
            target, CAMERA_DISTANCE, CAMERA_YAW, CAMERA_PITCH, 0.0, 2, physicsClientId=cid
        )
        proj = p.computeProjectionMatrixFOV(
            FIELD_OF_VIEW, self.width / self.height, 0.01, 10.0, physicsClientId=cid
        )
        _, _, rgba, _, _ = p.getCameraImage(
            self.width,
            self.height,
            view,
            proj,
            renderer=p.ER_TINY_RENDERER,
            lightDirection=[1.0, 1.0, 2.0],
            shadow=0,
            physicsClientId=cid,
        )
        image = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3]
        self.frames.append(image.copy())
        self.times.append(float(t))

    def save(self, path: str | Path) -> Path:
        """Write the frames as an animated GIF at real-time speed; returns the path."""
        from PIL import Image

        if not self.frames:
            raise InvalidValue("GIF", str(path), "no frame was recorded")
        path = Path(path)
        images = [Image.fromarray(f) for f in self.frames]
        duration = max(20, 10 * round(100.0 * self.frame_time))  # [ms], GIF counts 10 ms units
        images[0].save(path, save_all=True, append_images=images[1:], duration=duration, loop=0)
        return path
