"""Compiled kernels: where their cache lives."""

from __future__ import annotations

from pathlib import Path

import pytest

from reduced.model.compiled import cache_dir


@pytest.mark.parametrize(
    ("env", "expected"),
    [
        ({"NUMBA_CACHE_DIR": "/n", "SELFRIGHT_CACHE_DIR": "/s", "XDG_CACHE_HOME": "/x"}, "/n"),
        ({"SELFRIGHT_CACHE_DIR": "/s", "XDG_CACHE_HOME": "/x"}, "/s"),
        ({"XDG_CACHE_HOME": "/x"}, "/x/selfright/numba"),
    ],
)
def test_cache_folder_precedence(monkeypatch, env: dict[str, str], expected: str) -> None:
    """NUMBA_CACHE_DIR wins, then SELFRIGHT_CACHE_DIR, then the XDG cache folder."""
    for name in ("NUMBA_CACHE_DIR", "SELFRIGHT_CACHE_DIR", "XDG_CACHE_HOME"):
        monkeypatch.delenv(name, raising=False)
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    assert cache_dir() == Path(expected)


def test_cache_folder_defaults_to_the_home_cache(monkeypatch, tmp_path: Path) -> None:
    """With nothing set, the cache is ~/.cache/selfright/numba of the user."""
    for name in ("NUMBA_CACHE_DIR", "SELFRIGHT_CACHE_DIR", "XDG_CACHE_HOME"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert cache_dir() == tmp_path / ".cache" / "selfright" / "numba"
