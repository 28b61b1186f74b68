"""Terrain as a ground height per step.

The ground under step i (apex i -> apex i+1) is `ground(i)`; it becomes the
ground under the robot at apex i, the paper's model of a drop "at the apex".
Heights in metres, world frame (y up); the paper's Delta y is negative for a drop.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

from .params import ParameterError, _check


@dataclass(frozen=True)
class Terrain:
    kind: str = "level"                  # 'level' | 'step_down' | 'downhill' | 'sequence'
    step_height: float = 0.0             # step_down: signed height change at i_sd [m] (-0.2: 20 cm down)
    i_sd: int = 5                        # step_down: first step on the new level
    drop_per_step: float = 0.0           # downhill: signed change at every apex from i_start [m]
    i_start: int = 1                     # downhill: first lowered step
    heights: Tuple[float, ...] = ()      # sequence: ground of steps 0, 1, ...; the last one holds

    def __post_init__(self):
        _check("kind", self.kind, choices={"level", "step_down", "downhill", "sequence"})
        _check("step_height", self.step_height)
        _check("drop_per_step", self.drop_per_step)
        _check("i_sd", self.i_sd, integer=True, lo=0)
        _check("i_start", self.i_start, integer=True, lo=0)
        object.__setattr__(self, "heights", tuple(float(h) for h in self.heights))
        for j, h in enumerate(self.heights):
            _check(f"heights[{j}]", h)
        if self.kind == "sequence" and not self.heights:
            raise ParameterError("parameter 'heights' = () must list at least one ground height "
                                 "for terrain kind 'sequence'")

    def ground(self, i: int) -> float:
        if self.kind == "level":
            return 0.0
        if self.kind == "step_down":
            return self.step_height if i >= self.i_sd else 0.0
        if self.kind == "downhill":
            return self.drop_per_step * max(0, i - self.i_start + 1)
        return self.heights[min(i, len(self.heights) - 1)]
