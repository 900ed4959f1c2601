"""Sweeps of cases (trims, simulations, ...) on dask.distributed, with atomic results and resume.

>>> from wecs_ocp.batch import load_sweep, run_sweep
>>> summary = run_sweep(load_sweep("study.toml"), workers=2)   # doctest: +SKIP

A case is a pure function of the turbine file's text, its settings and its seed
(:mod:`wecs_ocp.batch.kinds`); the sweep file lists kinds, grids and seeds
(:mod:`wecs_ocp.batch.spec`); :func:`run_sweep` runs what is not finished yet
(:mod:`wecs_ocp.batch.runner`). dask is an optional dependency (extra ``batch``); with
``workers=0`` the cases run in this process without it.
"""
from __future__ import annotations

from . import closed_loop_kind  # noqa: F401  (registers the kind "closed_loop")
from .kinds import KINDS, KindSpec, Setting, get_kind, register_kind
from .runner import SweepSummary, finished, run_case, run_sweep
from .spec import Case, Sweep, load_sweep, scaled_turbine
from .store import cache_dir

__all__ = ["KINDS", "Case", "KindSpec", "Setting", "Sweep", "SweepSummary", "cache_dir", "finished", "get_kind",
           "load_sweep", "register_kind", "run_case", "run_sweep", "scaled_turbine"]
