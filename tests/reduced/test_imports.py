"""The package's names import lazily, and every module moved in 0.3.0 imports by its old name."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

from reduced._imports import MOVED


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_module_name_is_the_module_it_became(old: str) -> None:
    """``import <old name>`` warns once, naming the new module, and gives that very module."""
    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=MOVED[old].replace(".", r"\.")):
        module = importlib.import_module(old)
    assert module is importlib.import_module(MOVED[old])


def test_every_new_module_exists() -> None:
    """Each alias points at a module of the tree (none was renamed twice)."""
    for new in MOVED.values():
        assert importlib.util.find_spec(new) is not None, new


def test_light_modules_pull_in_no_pinocchio() -> None:
    """``reduced``, its errors and units import without Pinocchio, Numba or matplotlib (the
    robot-side plan reader relies on it); a package name still resolves on first use."""
    code = (
        "import sys, reduced, reduced.errors, reduced.model.units, reduced.model\n"
        "heavy = [m for m in ('pinocchio', 'numba', 'matplotlib') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "assert reduced.Gait.__module__ == 'reduced.gait'\n"
        "assert 'pinocchio' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
