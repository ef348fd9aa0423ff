r"""Compiled kernels: how the toolkit's hot loops are compiled (Numba), once, and cached.

Every compiled kernel of the toolkit is a plain Python function decorated with :func:`kernel`:
Numba compiles it to machine code at its first call (LLVM from the ``llvmlite`` wheel, so
nothing is built at install time) and caches the machine code on disk, so a later process
loads it instead of compiling again. The cache is per user: ``$SELFRIGHT_CACHE_DIR``, else
``$XDG_CACHE_HOME/selfright/numba``, else ``~/.cache/selfright/numba`` (a ``NUMBA_CACHE_DIR``
set by the user wins over all three). Numba keys the cache by the kernel's source file and
its argument types, so editing a kernel recompiles it.

Loading a cached kernel is quick (a few milliseconds each, 40 ms for the rollout's), but the
first kernel a process calls pays for Numba's compiler itself: its typing and lowering
registries, and with them SciPy's linear algebra, about 0.37 s of CPU on the 2-CPU
development machine. Worker processes forked after a kernel ran start with both.

The kernels are compiled for exactness, not speed tricks: no ``fastmath`` (IEEE arithmetic,
no reassociation), and NumPy's error model (a division by zero gives ±inf or NaN, as in the
NumPy code, instead of raising).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

F = TypeVar("F", bound=Callable[..., object])


def cache_dir() -> Path:
    """The folder of the compiled-kernel cache (see the module docstring)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    if os.environ.get("SELFRIGHT_CACHE_DIR"):
        return Path(os.environ["SELFRIGHT_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "selfright" / "numba"


# Numba reads its cache folder when it is first imported: set it before that import.
os.environ.setdefault("NUMBA_CACHE_DIR", str(cache_dir()))

import numba  # noqa: E402


def kernel(fn: F) -> F:
    """Compile ``fn`` in nopython mode, cached on disk, without fastmath (module docstring)."""
    return numba.njit(cache=True, nogil=True, error_model="numpy")(fn)
