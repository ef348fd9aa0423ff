"""How the distribution's packages import: names on first use, and moved modules by old name.

**Lazy names** (PEP 562). A package's ``__init__`` maps each public name to the module that
defines it (:func:`lazy`); the module is imported when the name is first used. So importing a
light module (``reduced.errors``, ``reduced.model.kinematics``, the plan reader of
``righting``) never pulls in Pinocchio, Numba or matplotlib.

**Moved modules.** 0.3.0 gave ``reduced`` its rooms (``model``, ``run``, ``cli``,
``experiment``, ``diagram``) and gave modules whose names meant different things in different
packages names of their own. Every old module name in :data:`MOVED` still imports, for one
release, as the module it became, with a :class:`DeprecationWarning` naming the new one
(CHANGELOG 0.3.0); the finder is consulted only for names no file answers.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings
from collections.abc import Callable
from types import ModuleType

MOVED = {  # old module → the module it became (0.3.0; removed in 0.4.0)
    "reduced.chain": "reduced.model.chain",
    "reduced.compiled": "reduced.model.compiled",
    "reduced.engine": "reduced.run.engine",
    "reduced.floor": "reduced.model.floor",
    "reduced.heatmap": "reduced.diagram.heatmap",
    "reduced.imported": "reduced.model.imported",
    "reduced.limits": "reduced.model.limits",
    "reduced.lock": "reduced.run.lock",
    "reduced.morphology": "reduced.model.morphology",
    "reduced.normal_form": "reduced.model.normal_form",
    "reduced.options": "reduced.cli.options",
    "reduced.params": "reduced.experiment.params",
    "reduced.progress": "reduced.cli.progress",
    "reduced.robot": "reduced.model.loading",
    "reduced.robustness": "reduced.experiment.robustness",
    "reduced.robustness_report": "reduced.experiment.robustness_report",
    "reduced.roll": "reduced.model.roll",
    "reduced.runner": "reduced.cli.runner",
    "reduced.sensitivity": "reduced.experiment.sensitivity",
    "reduced.sensitivity_plots": "reduced.experiment.sensitivity_plots",
    "reduced.shapes": "reduced.model.shapes",
    "reduced.units": "reduced.model.units",
    "reduced.urdf": "reduced.model.urdf",
    "landscape.robustness": "landscape.predicted_margins",
    "landscape.sensitivity": "landscape.predicted_sensitivity",
    "optimize.rest": "optimize.rest_branches",
    "optimize.righting": "optimize.nlp",
    "validation.options": "validation.cli.options",
    "validation.plots": "validation.simulated_plots",
    "validation.righting": "validation.closed_loop",
    "validation.robustness": "validation.simulated_margins",
    "validation.robustness_map": "validation.margin_map",
    "validation.sensitivity": "validation.simulated_sensitivity",
    "validation.statics": "validation.held_shapes",
}


class _Package(ModuleType):
    """A package with lazy names: a submodule the import system binds on it never hides the
    exported name of the same spelling (``landscape.compute`` is the function, not the module
    ``landscape/compute.py``), as when the names were imported eagerly."""

    _exports: dict[str, str]

    def __setattr__(self, name: str, value: object) -> None:
        if (
            isinstance(value, ModuleType)
            and name in self._exports
            and value.__name__ == f"{self.__name__}.{name}"
        ):
            return
        super().__setattr__(name, value)


def lazy(
    package: str, modules: dict[str, tuple[str, ...]]
) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` of a package whose names (``modules``: module → the
    names it defines) are imported on first use; a value is then cached in the package's
    namespace."""
    exports = {name: mod for mod, names in modules.items() for name in names}
    module = sys.modules[package]
    module.__class__ = _Package
    module._exports = exports

    def getattr_(name: str) -> object:
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(exports[name]), name)
        setattr(sys.modules[package], name, value)
        return value

    def dir_() -> list[str]:
        return sorted({*vars(sys.modules[package]), *exports})

    return getattr_, dir_


class _MovedFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports an old module name of :data:`MOVED` as the module it became."""

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return None

    def exec_module(self, module: ModuleType) -> None:
        new = MOVED[module.__name__]
        warnings.warn(
            f"{module.__name__} is now {new}; the old name goes in the next release",
            DeprecationWarning,
            stacklevel=2,
        )
        sys.modules[module.__name__] = importlib.import_module(new)


if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
    sys.meta_path.append(_MovedFinder())
