"""The whole process around the compiled core: ``landscape diagram --leg 0 --leg 11`` and
``landscape compute --leg 11`` as a user runs them, median of 5 (warm kernel cache).

Each command runs once first (kernels compiled and cached, files written), then
:data:`REPEATS` times into fresh folders; the medians and the spread of wall time, and the
median CPU time of the process and its children (less disturbed when the machine is shared),
are printed with the machine's load average. Targets: 1.5 s each.

Measured on the shared 2-CPU development machine (load 1–2 from other work; phases from
timestamps in the process, medians of 5, before → after the work on the process around the
compiled core):

=================================================  ===================  ===================
phase [s]                                          diagram --leg 0 -11  compute --leg 11
=================================================  ===================  ===================
start and imports (NumPy, Numba, Pinocchio, CLI)   0.56 → 0.58          0.58 → 0.59
computation (Numba's compiler 0.37, SciPy's hull   1.36 → 1.33          0.59 → 0.61
0.1, the kernels 0.04, then the rollouts or the
analysis)
files and plots after it                           0.81 → 0.27          0.70 → 0.51
exit                                               0.19 → 0.08          0.30 → 0.08
whole process                                      2.92 → 2.26          2.18 → 1.80
=================================================  ===================  ===================

What moved: the plots are drawn by processes forked before the computation, which import
matplotlib meanwhile and share the plots among the CPUs (:mod:`landscape.plot_process`;
the heatmaps take 0.31 s instead of 0.52, compute's four plots 0.47 s instead of 0.70); the
process ends without the interpreter's last garbage collections (:mod:`reduced.cli.runner`);
a diagram's 384 gaits are checked against the joint limits by their amplitudes
(:func:`reduced.model.limits.check_reach`, 0.1 s of CPU); on two forked workers the rollouts
take as long as in this process's two threads (1.37 s and 1.33 s under load 2, whole process
2.45 s and 2.50 s, medians of 11), each robot's first cell run here so that the workers
start with the compiled kernels. This script printed 2.44 s (CPU 4.11 s) and 2.12 s (CPU
3.44 s) at load 0.5, 3.16 s and 2.29 s before. What remains above the goal is fixed cost:
importing Numba (0.2 s) and loading its compiler (0.37 s), Python's imports of the toolkit
(0.15 s, mostly its dataclasses), and the rollouts themselves.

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
