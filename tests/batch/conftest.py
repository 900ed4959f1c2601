"""Shared pieces of the batch tests: a private cache folder and a sweep-file writer."""
from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> Path:
    path = tmp_path_factory.mktemp("cache")
    monkeypatch.setenv("WECS_OCP_CACHE", str(path))
    return path


@pytest.fixture
def sweep_file(tmp_path: Path) -> Callable[[str], Path]:
    def write(text: str, name: str = "sweep.toml") -> Path:
        path = tmp_path / name
        path.write_text("schema = 1\n" + text, encoding="utf-8")
        return path

    return write
