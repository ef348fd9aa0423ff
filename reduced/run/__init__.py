"""Running many jobs and owning their folders: executors, the folder lock, the files they
write (atomically)."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # name → the module that defines it, imported on first use
    "DaskEngine": "reduced.run.engine",
    "Engine": "reduced.run.engine",
    "LocalEngine": "reduced.run.engine",
    "Outcome": "reduced.run.engine",
    "folder_lock": "reduced.run.lock",
    "make_engine": "reduced.run.engine",
    "write_atomic": "reduced.run.files",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
