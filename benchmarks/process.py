"""The whole process around the compiled core: ``landscape diagram --leg 0 --leg 11`` and
``landscape compute --leg 11`` as a user runs them, median of 5 (warm kernel cache).

Each command runs once first (kernels compiled and cached, files written), then
:data:`REPEATS` times into fresh folders; the medians and the spread of wall time, and the
median CPU time of the process and its children (less disturbed when the machine is shared),
are printed with the machine's load average. Targets: 1.5 s each.

Run: ``python benchmarks/process.py``.
"""

from __future__ import annotations

import os
import resource
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

REPEATS = 5
COMMANDS = (
    ("landscape", "diagram", "--leg", "0", "--leg", "11"),
    ("landscape", "compute", "--leg", "11"),
)
TARGET_S = 1.5  # [s] whole-process goal of each command


def _cpu() -> float:
    """CPU time [s] (user + system) of this process's finished children so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run(command: tuple[str, ...], out: Path) -> tuple[float, float]:
    """Wall and CPU time [s] of one run of ``command`` writing into ``out``."""
    exe = shutil.which(command[0])
    if exe is None:
        raise SystemExit(f"{command[0]} is not on PATH: pip install -e .")
    start, cpu = time.perf_counter(), _cpu()
    subprocess.run([exe, *command[1:], "--out", str(out)], check=True, capture_output=True)
    return time.perf_counter() - start, _cpu() - cpu


def main() -> None:
    """Print the medians of the whole-process times."""
    print(f"load average {os.getloadavg()[0]:.2f} before")
    with tempfile.TemporaryDirectory() as tmp:
        for command in COMMANDS:
            _run(command, Path(tmp) / "warm")
            runs = [_run(command, Path(tmp) / f"run{i}") for i in range(REPEATS)]
            times = [wall for wall, _ in runs]
            median = statistics.median(times)
            verdict = "within" if median <= TARGET_S else "above"
            print(
                f"{' '.join(command)}: median {median:.2f} s of {REPEATS} "
                f"(min {min(times):.2f}, max {max(times):.2f}; CPU median "
                f"{statistics.median(cpu for _, cpu in runs):.2f} s); {verdict} the "
                f"{TARGET_S} s goal"
            )
    print(f"load average {os.getloadavg()[0]:.2f} after")


if __name__ == "__main__":
    main()
