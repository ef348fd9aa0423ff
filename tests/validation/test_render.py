"""The GIF renderer: colours head → tail, legs apart, overlay, size, frame rate, clipping."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from reduced import protocol
from reduced.errors import InvalidValue
from reduced.model.loading import load_robot
from validation.render import (
    FRAME_RATE,
    HEIGHT,
    LEG_COLOUR,
    SHADES,
    VIRIDIS,
    WIDTH,
    GifRecorder,
    _box_size,
    _clip_to_box,
    link_colours,
)
from validation.sim import Simulator
from validation.trial_jobs import cell_jobs, trial_gait, trial_perturbation

CYCLES = 1.0  # gait cycles of the recorded trial (4 s: 40 frames)
ATOL_PX = 1e-9  # [px]
ATOL_RAD = 0.01  # [rad] overlay numbers are printed with two decimals
FIXED_SLOTS = 4  # floor, grid, text, panel


@pytest.fixture(scope="module")
def recorded() -> GifRecorder:
    """A recorder after one gait cycle of the 11 cm robot at A = π/4, ξ = 0."""
    model = load_robot(None, 0.11, None, None)
    cell = protocol.Cell.two_wave(11.0, math.pi / 4, 0.0)
    (job,) = cell_jobs(model, cell, protocol.Protocol(trials=1, cycles=CYCLES))
    proto, config = job.protocol, job.config.sim
    with Simulator(model, config) as sim:
        recorder = GifRecorder(config.timestep, proto.period, cycles=proto.cycles)
        gait, pert = trial_gait(job, model.n_joints), trial_perturbation(job)
        sim.trial(gait, pert, proto.cycles, True, observer=recorder)
    return recorder


def test_link_colours_run_head_to_tail_along_viridis() -> None:
    """The head module is viridis' violet end, the tail its yellow end, the leg colour neither."""
    colours = link_colours(10)
    assert colours[0].tolist() == VIRIDIS[0].tolist()
    assert colours[-1].tolist() == VIRIDIS[-1].tolist()
    assert len({tuple(c) for c in colours}) == 10
    assert tuple(LEG_COLOUR) not in {tuple(c) for c in colours}


def test_frames_are_sampled_at_the_frame_rate(recorded: GifRecorder) -> None:
    """One frame every 1/FRAME_RATE s of gait time over the whole trial."""
    times = np.diff(recorded.times)
    assert times == pytest.approx(1.0 / FRAME_RATE)
    assert len(recorded.times) == round(CYCLES * 4.0 * FRAME_RATE)


def test_gif_is_640x480_real_time(recorded: GifRecorder, tmp_path: Path) -> None:
    """The GIF has the default size, every frame and 100 ms per frame (real time)."""
    from PIL import Image

    path = recorded.save(tmp_path / "roll.gif", quiet=True)
    with Image.open(path) as image:
        assert image.size == (WIDTH, HEIGHT) == (640, 480)
        assert image.n_frames == len(recorded.times)
        assert image.info["duration"] == round(1000 / FRAME_RATE)


def test_frame_shows_head_tail_and_leg_colours(recorded: GifRecorder) -> None:
    """A frame holds pixels of the head's, the tail's and the legs' colours (different slots)."""
    indices = set(np.unique(np.asarray(recorded.frame(20, text=False))).tolist())
    slots = {(i - FIXED_SLOTS) // SHADES for i in indices if i >= FIXED_SLOTS}
    n = 10  # links of the reference robot
    assert {0, n - 1, n} <= slots  # head module, tail module, legs


def test_overlay_is_drawn_top_left_only(recorded: GifRecorder) -> None:
    """The overlay changes the top-left panel of a frame and nothing in its lower half."""
    plain = np.asarray(recorded.frame(0, text=False))
    text = np.asarray(recorded.frame(0))
    assert (plain[:40, :200] != text[:40, :200]).any()
    assert (plain[HEIGHT // 2 :] == text[HEIGHT // 2 :]).all()


def test_overlay_text_gives_t_phase_and_roll(recorded: GifRecorder) -> None:
    """The overlay prints t [s], ωt = 2πt/T [rad] and γ [rad] of its frame (inverted: γ ≈ π)."""
    words = recorded.overlay(0).split()
    t, phase, gamma = float(words[2]), float(words[6]), float(words[10])
    assert t == pytest.approx(recorded.times[0], abs=ATOL_RAD)
    assert phase == pytest.approx(2 * math.pi * recorded.times[0] / 4.0, abs=ATOL_RAD)
    assert abs(gamma) == pytest.approx(math.pi, abs=0.5)


def test_clip_to_box_cuts_and_drops_segments() -> None:
    """A segment through the image is cut at its edges; one beside the image is dropped."""
    lines = np.array([[[-100.0, 50.0], [300.0, 50.0]], [[-10.0, -10.0], [-5.0, 90.0]]])
    (cut,) = _clip_to_box(lines, 200, 100)
    np.testing.assert_allclose(cut, [[0.0, 50.0], [199.0, 50.0]], atol=ATOL_PX)


def test_mesh_visuals_are_refused() -> None:
    """A mesh visual cannot be drawn as a box: InvalidValue, not a wrong picture."""
    with pytest.raises(InvalidValue):
        _box_size(5, (1.0, 1.0, 1.0))
