"""Modal results of a component or a model: frequencies, damping ratios, named modes."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ModalResult:
    """Modes sorted by ascending natural frequency.

    component : str; sections : int or None; rotor_speed_rpm : float (rpm);
    frequencies_hz : (n,) (Hz) undamped natural frequencies; damping_ratios : (n,) (-);
    names : list of mode names; shapes : (n_dof, n) mode shapes (columns), or None;
    dof_names : names of the rows of ``shapes``; positions : (n_dof,) (m) spanwise coordinate of
    each row where that means something (beams), else None.
    """

    component: str
    sections: int | None
    rotor_speed_rpm: float
    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    names: tuple[str, ...]
    shapes: np.ndarray | None = None
    dof_names: tuple[str, ...] = ()
    positions: np.ndarray | None = None

    def to_dict(self) -> dict[str, object]:
        """The JSON form (the keys the CLI prints)."""
        return {
            "component": self.component,
            "sections": self.sections,
            "rotor_speed_rpm": self.rotor_speed_rpm,
            "frequencies_hz": [float(f) for f in self.frequencies_hz],
            "damping_ratios": [float(z) for z in self.damping_ratios],
            "names": list(self.names),
        }


def ordinal(k: int) -> str:
    """1 -> '1st', 2 -> '2nd', 3 -> '3rd', 4 -> '4th', ..."""
    if 10 <= k % 100 <= 20:
        suffix = "th"
    else:
        suffix = {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"{k}{suffix}"
