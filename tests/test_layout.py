"""The house's size rule (STYLE.md: files of 50–300 lines, split before 400) holds for every
module of the five packages."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("reduced", "landscape", "optimize", "validation", "righting")
MAX_LINES = 400


def _modules(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


@pytest.mark.parametrize("package", PACKAGES)
def test_no_module_is_over_the_limit(package: str) -> None:
    """Every module of the package has at most MAX_LINES lines."""
    modules = _modules(package)
    assert modules, f"{package}/ holds no module"
    lengths = {p.relative_to(ROOT).as_posix(): len(p.read_text(encoding="utf-8").splitlines())
               for p in modules}  # fmt: skip
    assert {name: n for name, n in lengths.items() if n > MAX_LINES} == {}
