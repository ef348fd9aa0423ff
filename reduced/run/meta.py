"""A run folder's ``meta.json``: the settings its data was made with, read and compared.

A resumable run (a sweep, a margin map) writes its settings' fingerprint into the folder's
metadata file and refuses to resume into a folder whose fingerprint differs, so that no data
of other settings is ever mixed in. The file is read through the one typed loader
(:mod:`reduced.schema`): a file that is not JSON, not a JSON object, or whose ``fingerprint``
is not an object, is one error naming the file; fingerprints are compared by value (3 equals
3.0: older files wrote whole numbers).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from reduced.errors import InvalidValue
from reduced.schema import Instance, Opt, Table, read_json

META = Table({"fingerprint": Opt(Instance(dict), None)}, extra="keep")  # what is checked


def read_meta(path: str | Path) -> dict[str, Any]:
    """A folder's metadata file, checked (:data:`META`)."""
    return read_json(path, META)


def check_settings(path: str | Path, fingerprint: dict[str, Any], what: str = "run") -> None:
    """Refuse a folder whose metadata ``path`` holds a ``what`` of other settings (nothing to
    refuse when there is no such file or it has no fingerprint)."""
    path = Path(path)
    if not path.exists():
        return
    old = read_meta(path)["fingerprint"]
    new = json.loads(json.dumps(fingerprint))  # as the file holds it (tuples → lists, …)
    if old is not None and old != new:
        changed = sorted(k for k in {*new, *old} if old.get(k) != new.get(k))
        raise InvalidValue(
            "--out", str(path.parent), f"holds a {what} with other settings ({', '.join(changed)})"
        )
