"""The house rules of the tree (STYLE.md): the direction of imports, one CLI layout, one
emitter, one place that locks a folder, file sizes, names, benchmarks that shadow nothing."""

from __future__ import annotations

import ast
import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from reduced.cli.emit import emit

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("reduced", "landscape", "optimize", "validation", "righting")
MAX_LINES = 400  # STYLE.md: split a module before it reaches this
ALLOWED = {  # package → the packages it may import (STYLE.md's direction of imports)
    "reduced": set(),
    "landscape": {"reduced"},
    "optimize": {"reduced", "landscape"},
    "righting": {"reduced", "landscape", "optimize"},
    "validation": {"reduced", "landscape", "righting"},
}
LAYOUT = ("__init__.py", "parser.py", "commands.py", "printing.py")  # every package's cli/


def _modules() -> list[Path]:
    return sorted(p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py"))


def _tree(path: Path) -> ast.Module:
    return ast.parse(path.read_text(encoding="utf-8"), str(path))


def _imports(path: Path) -> set[str]:
    """The top-level packages of ours a module imports."""
    out = set()
    for node in ast.walk(_tree(path)):
        names = []
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        out |= {n.split(".")[0] for n in names if n.split(".")[0] in PACKAGES}
    return out


@pytest.mark.parametrize("package", PACKAGES)
def test_imports_go_one_way(package: str) -> None:
    """A package imports only the packages below it; reduced imports none of the others, and
    only righting's planner and its own CLI reach for landscape or optimize."""
    for path in (ROOT / package).rglob("*.py"):
        foreign = _imports(path) - {package}
        assert foreign <= ALLOWED[package], (path, foreign)
        if package == "righting" and path.name not in ("planner.py",):
            assert not foreign & {"landscape", "optimize"} or "cli" in path.parts, path


def test_no_module_is_over_the_size_limit() -> None:
    """Every module of the five packages holds fewer than 400 lines."""
    long = {str(p.relative_to(ROOT)): n for p in _modules()
            if (n := len(p.read_text().splitlines())) > MAX_LINES}  # fmt: skip
    assert long == {}


def test_every_console_script_has_the_one_cli_layout() -> None:
    """Each package's command line is cli/{__init__,parser,commands,printing}.py, its parser
    module defining get_argument_parser and main."""
    for package in PACKAGES:
        folder = ROOT / package / "cli"
        assert all((folder / name).exists() for name in LAYOUT), package
        defined = {
            n.name for n in _tree(folder / "parser.py").body if isinstance(n, ast.FunctionDef)
        }
        assert {"get_argument_parser", "main"} <= defined, package


def test_every_printed_json_goes_through_emit() -> None:
    """No module prints ``json.dumps(...)`` itself: results reach stdout through
    reduced.cli.emit.emit, which makes them strict JSON."""
    for path in _modules():
        for node in ast.walk(_tree(path)):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "print":
                inner = [a for a in node.args if isinstance(a, ast.Call)]
                dumps = [c for c in inner if getattr(c.func, "attr", None) == "dumps"]
                assert not dumps or path.name == "emit.py", f"{path}:{node.lineno}"


def test_emit_prints_strict_json_or_the_printer_lines(capsys: pytest.CaptureFixture) -> None:
    """NaN and ±inf become null, NumPy numbers plain numbers; without --json the printer's
    lines are printed as they are."""
    result = {"p": math.nan, "a": np.float64(0.5), "n": np.int64(3), "v": np.array([1.0, math.inf])}
    emit(result, as_json=True)
    assert json.loads(capsys.readouterr().out) == {"p": None, "a": 0.5, "n": 3, "v": [1.0, None]}
    emit(result, as_json=False, text=lambda r: [f"a = {r['a']}", "done"])
    assert capsys.readouterr().out == "a = 0.5\ndone\n"


def test_the_folder_lock_is_taken_in_one_place() -> None:
    """Only reduced.run.folder calls folder_lock: every writer holds its folder through it."""
    callers = {
        str(p.relative_to(ROOT))
        for p in _modules()
        for node in ast.walk(_tree(p))
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "folder_lock"
    }
    assert callers == {"reduced/run/folder.py"}


def test_module_names_do_not_repeat_across_packages() -> None:
    """A module's file name says what it holds, once in the tree; only the package files and
    the one CLI layout's files repeat (they mean the same in every package)."""
    names = Counter(
        p.name for p in _modules() if p.name not in ("__init__.py", "__main__.py")
        and p.parent.name != "cli"
    )  # fmt: skip
    assert [name for name, n in names.items() if n > 1] == []


def test_benchmarks_shadow_no_package_and_patch_no_path() -> None:
    """A benchmark run as a script finds the installed packages: none is named like one, and
    none edits sys.path."""
    for path in (ROOT / "benchmarks").glob("*.py"):
        assert path.stem not in PACKAGES, path
        assert "sys.path" not in path.read_text(), path
