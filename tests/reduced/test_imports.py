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


@pytest.mark.parametrize(
    ("package", "name"),
    [("landscape", "compute"), ("landscape", "energy"), ("validation", "sweep")],
)
def test_an_exported_name_is_not_hidden_by_its_module(package: str, name: str) -> None:
    """A package's exported function keeps its name when its same-named module is imported
    (``validation.sweep(...)`` stays the function, as the README shows it)."""
    importlib.import_module(f"{package}.{name}")
    value = getattr(importlib.import_module(package), name)
    assert callable(value) and not isinstance(value, type(sys))


def test_importing_a_package_imports_none_of_its_heavy_modules() -> None:
    """``import landscape, optimize, validation`` alone pulls in no Pinocchio, Numba, SciPy,
    CasADi, PyBullet or matplotlib: each name is imported on first use."""
    code = (
        "import sys, landscape, optimize, validation, righting.plan\n"
        "mods = ('pinocchio', 'numba', 'scipy', 'casadi', 'pybullet', 'matplotlib')\n"
        "heavy = [m for m in mods if m in sys.modules]\n"
        "assert not heavy, heavy\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
