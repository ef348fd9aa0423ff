"""What ``validate run --gif`` costs: the same run with and without the GIF, as subprocesses.

Runs ``validate run --leg 11 --amplitude pi/4 --trials 1`` (3 cycles, 12 s of gait time, 120
frames at 640 × 480) :data:`REPEATS` times each way, alternating, and prints the medians of
wall time and of CPU time (user + system, which a shared machine disturbs less) and their
ratios; the target is a ratio ≤ 2.

Run: ``python benchmarks/gif.py`` (about 10 s; the machine may be shared).
"""

from __future__ import annotations

import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPEATS = 3
ARGV = ["run", "--leg", "11", "--amplitude", "pi/4", "--trials", "1"]


def _run(extra: list[str]) -> tuple[float, float]:
    """Wall and CPU time [s] of one ``validate`` subprocess."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "validation", *ARGV, *extra], check=True, capture_output=True
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return wall, cpu


def main() -> None:
    """Print the medians and ratios."""
    times: dict[str, list[tuple[float, float]]] = {"without": [], "with": []}
    with tempfile.TemporaryDirectory() as folder:
        gif = str(Path(folder) / "run.gif")
        for _ in range(REPEATS):
            times["without"].append(_run([]))
            times["with"].append(_run(["--gif", gif]))
    medians = {
        key: (statistics.median(w for w, _ in runs), statistics.median(c for _, c in runs))
        for key, runs in times.items()
    }
    for key, (wall, cpu) in medians.items():
        print(f"{key:>7} --gif: wall {wall:.2f} s, CPU {cpu:.2f} s (medians of {REPEATS})")
    (w0, c0), (w1, c1) = medians["without"], medians["with"]
    print(f"ratio: wall {w1 / w0:.2f}, CPU {c1 / c0:.2f} (target ≤ 2)")


if __name__ == "__main__":
    main()
