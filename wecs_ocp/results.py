"""Labelled, array-valued results: every variable by name with its unit, over time.

Written to CSV (a header of ``name [unit]`` columns, metadata as ``#`` comment lines) or, with
the ``io`` extra, NetCDF through xarray. Both read back to an identical result.
"""
from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ParameterError


@dataclass(frozen=True)
class TimeSeries:
    """Time t (s, shape (n_t,)) and variables ``data`` (n_t, n_var) with names and units."""

    t: np.ndarray
    names: tuple[str, ...]
    units: tuple[str, ...]
    data: np.ndarray
    meta: dict[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.data.shape != (len(self.t), len(self.names)) or len(self.units) != len(self.names):
            raise ParameterError(f"TimeSeries: data {self.data.shape} does not match {len(self.t)} times "
                                 f"x {len(self.names)} names")

    def __contains__(self, name: str) -> bool:
        return name in self._index

    @property
    def _index(self) -> dict[str, int]:
        return {n: i for i, n in enumerate(self.names)}

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            import difflib
            close = difflib.get_close_matches(name, self.names, n=3)
            raise KeyError(f"no variable '{name}'" + (f"; did you mean {', '.join(close)}?" if close else "")) from None

    def unit(self, name: str) -> str:
        return self.units[self._index[name]]

    def window(self, t0: float, t1: float) -> TimeSeries:
        keep = (self.t >= t0 - 1e-12) & (self.t <= t1 + 1e-12)
        return TimeSeries(self.t[keep], self.names, self.units, self.data[keep], dict(self.meta))

    def with_columns(self, columns: dict[str, tuple[np.ndarray, str]]) -> TimeSeries:
        """A copy with extra (or replaced) columns: name -> (values (n_t,), unit)."""
        names, units, data = list(self.names), list(self.units), [self.data]
        extra = []
        for k, (v, u) in columns.items():
            if k in self._index:
                raise ParameterError(f"column '{k}' exists already")
            names.append(k)
            units.append(u)
            extra.append(np.asarray(v, dtype=float).reshape(-1, 1))
        return TimeSeries(self.t, tuple(names), tuple(units), np.hstack(data + extra), dict(self.meta))

    # ---- files -----------------------------------------------------------------------------
    def to_csv(self, path: str | Path) -> Path:
        p = Path(path)
        with open(p, "w", newline="") as fh:
            fh.write(f"# meta: {json.dumps(self.meta, default=str)}\n")
            w = csv.writer(fh)
            w.writerow(["t [s]", *(f"{n} [{u}]" for n, u in zip(self.names, self.units, strict=True))])
            for ti, row in zip(self.t, self.data, strict=True):
                w.writerow([repr(float(ti)), *(repr(float(v)) for v in row)])
        return p

    @classmethod
    def from_csv(cls, path: str | Path) -> TimeSeries:
        p = Path(path)
        try:
            lines = p.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise ParameterError(f"{p}: cannot read the result file ({exc})") from None
        meta: dict[str, object] = {}
        if lines and lines[0].startswith("# meta: "):
            meta = json.loads(lines[0][len("# meta: "):])
            lines = lines[1:]
        rows = list(csv.reader(lines))
        if not rows or not rows[0] or rows[0][0] != "t [s]":
            raise ParameterError(f"{p}: not a wecs-ocp result file (expected a header starting with 't [s]')")
        names, units = [], []
        for col in rows[0][1:]:
            name, _, unit = col.rpartition(" [")
            names.append(name)
            units.append(unit[:-1])
        arr = np.array([[float(v) for v in r] for r in rows[1:]], dtype=float).reshape(-1, len(rows[0]))
        return cls(arr[:, 0], tuple(names), tuple(units), arr[:, 1:], meta)

    def to_netcdf(self, path: str | Path) -> Path:
        """NetCDF through xarray (extra ``io``)."""
        try:
            import xarray as xr
        except ImportError:
            raise ParameterError("NetCDF output needs xarray: pip install 'wecs-ocp[io]'; or write .csv") from None
        ds = xr.Dataset({n: ("t", self.data[:, i], {"units": u}) for i, (n, u) in enumerate(zip(self.names, self.units,
                                                                                                    strict=True))},
                        coords={"t": ("t", self.t, {"units": "s"})}, attrs={"meta": json.dumps(self.meta, default=str)})
        ds.to_netcdf(path)
        return Path(path)

    @classmethod
    def from_netcdf(cls, path: str | Path) -> TimeSeries:
        try:
            import xarray as xr
        except ImportError:
            raise ParameterError("NetCDF input needs xarray: pip install 'wecs-ocp[io]'") from None
        with xr.open_dataset(path) as ds:
            names = tuple(n for n in ds.data_vars)
            data = np.column_stack([ds[n].values for n in names]) if names else np.zeros((ds.sizes["t"], 0))
            return cls(ds["t"].values.astype(float), names, tuple(ds[n].attrs.get("units", "") for n in names),
                       data.astype(float), json.loads(ds.attrs.get("meta", "{}")))

    def save(self, path: str | Path) -> Path:
        """Write by extension: .csv or .nc."""
        p = Path(path)
        if p.suffix == ".csv":
            return self.to_csv(p)
        if p.suffix == ".nc":
            return self.to_netcdf(p)
        raise ParameterError(f"{p}: expected a .csv or .nc file name")
