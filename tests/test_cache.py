"""The bounded content-keyed cache: bound, least-recently-used order, turbines by content, objects by identity."""
from __future__ import annotations

import gc

import numpy as np
import pytest

from wecs_ocp.cache import CACHE_ENV, Cache, content_key, source_digest, stored, value_digest
from wecs_ocp.errors import ParameterError
from wecs_ocp.parameters import load_turbine, with_changes


class Built:
    """An object without value equality (keyed by identity)."""


def counting(cache: Cache, key: object) -> tuple[object, list[int]]:
    calls: list[int] = []
    value = cache.get(key, lambda: calls.append(1) or len(cache))
    return value, calls


def test_bound_and_least_recently_used_order():
    cache: Cache[int] = Cache(3)
    for k in range(3):
        cache.get(k, lambda k=k: k)
    cache.get(0, lambda: -1)          # a hit: 0 becomes the most recent
    cache.get(3, lambda: 3)           # evicts 1, the least recently used
    assert len(cache) == 3
    assert 0 in cache and 1 not in cache and 2 in cache and 3 in cache
    for k in range(10, 30):
        cache.get(k, lambda k=k: k)
    assert len(cache) == 3


def test_turbines_by_content():
    cache: Cache[int] = Cache(8)
    a, b = load_turbine(), load_turbine()
    c = with_changes(a, shafts={"K_hs": a.shafts.K_hs * (1 + 1e-12)})
    assert a is not b
    _, first = counting(cache, (a, "dq"))
    _, again = counting(cache, (b, "dq"))
    _, other = counting(cache, (c, "dq"))
    _, preset = counting(cache, (a, "paper"))
    assert (first, again, other, preset) == ([1], [], [1], [1])
    assert len(cache) == 3


def test_arrays_and_numbers_by_value():
    assert content_key(np.array([1.0, 2.0])) == content_key(np.array([1.0, 2.0]))
    assert content_key(np.array([1.0, 2.0])) != content_key(np.array([1.0, 2.0 + 1e-15]))
    assert content_key(np.array([1.0, 2.0])) != content_key(np.array([[1.0, 2.0]]))
    assert content_key(1) != content_key(1.0) and content_key(float("nan")) == content_key(float("nan"))


def test_objects_by_identity_and_dropped_with_them():
    cache: Cache[str] = Cache(8)
    obj, twin = Built(), Built()
    cache.get((obj, 1), lambda: "obj")
    assert cache.get((obj, 1), lambda: "rebuilt") == "obj"
    assert cache.get((twin, 1), lambda: "twin") == "twin"
    assert len(cache) == 2
    del obj
    gc.collect()
    assert len(cache) == 1


def test_bound_must_be_positive():
    with pytest.raises(ParameterError, match="maxsize"):
        Cache(0)


def test_stored_values_are_computed_once_per_content(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    a, b = load_turbine(), load_turbine()
    c = with_changes(a, shafts={"K_hs": a.shafts.K_hs * (1 + 1e-12)})
    calls: list[str] = []

    def value(name: str) -> dict[str, object]:
        calls.append(name)
        return {"name": name, "array": np.arange(3.0)}
    first = stored("probe", a, lambda: value("a"))
    again = stored("probe", b, lambda: value("b"))            # equal content: read back from disk
    other = stored("probe", c, lambda: value("c"))            # one parameter differs: its own entry
    kind = stored("other-kind", a, lambda: value("kind"))
    assert calls == ["a", "c", "kind"]
    assert again["name"] == "a" and np.array_equal(again["array"], first["array"]) and other["name"] == "c"
    assert kind["name"] == "kind"
    assert len(list((tmp_path / "values" / "probe").glob("*.pickle"))) == 2
    assert not list((tmp_path / "values" / "probe").glob(".value-*"))    # no temporary file left


def test_a_broken_stored_value_is_computed_again(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    stored("probe", 1.5, lambda: "first")
    (entry,) = (tmp_path / "values" / "probe").glob("*.pickle")
    entry.write_bytes(entry.read_bytes()[:5])                 # truncated
    assert stored("probe", 1.5, lambda: "again") == "again"
    assert stored("probe", 1.5, lambda: "not called") == "again"


def test_an_unwritable_store_returns_the_value_unkept(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    (tmp_path / "values").write_text("a file where the folder would be")
    assert stored("probe", 2, lambda: "computed") == "computed"
    assert stored("probe", 2, lambda: "computed again") == "computed again"


def test_a_stored_value_needs_arguments_with_content():
    with pytest.raises(ParameterError, match="without a value key"):
        value_digest("probe", (load_turbine(), Built()))


def test_the_code_is_part_of_the_name(monkeypatch):
    assert len(source_digest()) == 64
    name = value_digest("probe", 1)
    assert name != value_digest("probe", 2) and name != value_digest("other", 1)
    monkeypatch.setattr("wecs_ocp.cache.source_digest", lambda: "0" * 64)   # other sources or library versions
    assert value_digest("probe", 1) != name
