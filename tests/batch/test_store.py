"""Atomic JSON writes, the private content-addressed cache."""
from __future__ import annotations

import json
import os

import numpy as np
import pytest

from wecs_ocp.batch.store import atomic_write_json, cache_dir, cached_text, canonical_json, read_json, sha256_text
from wecs_ocp.errors import ParameterError


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path):
    path = tmp_path / "r.json"
    atomic_write_json(path, {"a": np.float64(1.5), "b": np.arange(3), "c": float("nan")})
    assert json.loads(path.read_text()) == {"a": 1.5, "b": [0, 1, 2], "c": None}
    with pytest.raises(TypeError):
        atomic_write_json(path, {"a": object()})          # not JSON: fails half-way through the dump
    assert json.loads(path.read_text())["a"] == 1.5        # the old content is intact
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]   # no temporary file left behind


def test_read_json_of_a_truncated_file_is_none(tmp_path):
    path = tmp_path / "r.json"
    path.write_text('{"a": [1, 2', encoding="utf-8")
    assert read_json(path) is None and read_json(tmp_path / "missing.json") is None


def test_canonical_json_does_not_depend_on_key_order():
    assert canonical_json({"b": 1, "a": [1.0, 2]}) == canonical_json({"a": [1.0, 2], "b": 1})
    assert sha256_text("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"  # FIPS 180-2 vector


def test_cache_is_private_keyed_by_content_and_repaired_when_tampered(private_cache):
    assert cache_dir() == private_cache.resolve()
    path = cached_text("hello", ".toml")
    assert path.name == sha256_text("hello") + ".toml" and path.read_text() == "hello"
    assert path.parent.stat().st_mode & 0o077 == 0                       # folder private to the user
    path.write_text("tampered", encoding="utf-8")
    assert cached_text("hello", ".toml").read_text() == "hello"          # a mismatching file is rewritten


def test_cache_is_never_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.setenv("WECS_OCP_CACHE", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError, match="working directory"):
        cache_dir()
    monkeypatch.delenv("WECS_OCP_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == (tmp_path / "xdg" / "wecs-ocp").resolve()
    assert os.path.isdir(tmp_path / "xdg" / "wecs-ocp")
