"""Running many jobs and owning their folders: executors, the folder lock, the files they
write (atomically)."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # module → the public names it defines, each imported on first use
    "reduced.run.engine": ("DaskEngine", "Engine", "LocalEngine", "Outcome", "make_engine"),
    "reduced.run.files": ("write_atomic",),
    "reduced.run.lock": ("folder_lock",),
}
__all__ = sorted(name for names in _EXPORTS.values() for name in names)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
