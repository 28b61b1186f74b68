"""Terrain distributions and the score of a controller over them (the schedule tuner's
objective, issue 13).

A `Distribution` draws terrains seeded: single drops of a random height at a random apex,
double drops (two random heights, 10-40 steps apart) and, for VP_B, downhill runs (a
random drop per step from a random apex to the end, the paper's downhill). Heights are
stratified (every draw of n terrains of a kind covers the height range evenly), so a
small training set still holds the small and the large drops.

A run is scored against the level gait it started on (a downhill's periodic gait has the
same apex speed and mean pitch, library.py): recovered as the project defines it (from
RECOVER_WITHIN steps after the last ground change, `hold` steps with the apex speed within
1 % and the mean pitch within 1 deg), the tuner with a shorter hold than the benchmark.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from ..core.batch import StopBounds
from ..core.kernel import off_bounds
from .cases import PITCH_TOL, RECOVER_WITHIN, SPEED_TOL

KINDS = ("single", "double", "downhill")
TRAIN_HOLD = 150           # steps held after the recovery point, while tuning
# fall: worse than any run that stands, by how early it fell
FALL_COST, OFF_COST = 1e4, 100.0
FELL = ("fall", "damping_limit", "error")      # the run statuses of a run that did not stand


@dataclass(frozen=True)
class Sample:
    """One terrain: the ground drops by `drops[0]` at apex `step` (double: by `drops[1]`
    again `gap` steps later; downhill: by `drops[0]` at every apex from `step` on)."""
    kind: str
    step: int
    drops: Tuple[float, ...]          # m, > 0 down
    gap: int = 0

    @property
    def last_change(self) -> int:
        """The apex from which recovery is judged minus RECOVER_WITHIN."""
        return self.step + self.gap

    def n_steps(self, hold: int) -> int:
        return self.last_change + RECOVER_WITHIN + hold

    def heights(self, hold: int) -> Tuple[float, ...]:
        """Ground of steps 0, 1, ..., the last one held (Terrain kind 'sequence')."""
        if self.kind == "single":
            return (0.0,) * self.step + (-self.drops[0],)
        if self.kind == "double":
            return ((0.0,) * self.step + (-self.drops[0],) * self.gap
                    + (-self.drops[0] - self.drops[1],))
        n = self.n_steps(hold)
        return (0.0,) * self.step + tuple(-self.drops[0] * (k + 1)
                                          for k in range(n + 1 - self.step))

    def terrain(self, hold: int):
        from ..core.terrain import Terrain
        if self.kind == "downhill":
            return Terrain(kind="downhill", drop_per_step=-self.drops[0], i_start=self.step)
        return Terrain(kind="sequence", heights=self.heights(hold))

    def label(self) -> str:
        cm = "+".join(f"{100 * d:.1f}" for d in self.drops)
        return f"{self.kind} {cm} cm at {self.step}" + (f" gap {self.gap}" if self.gap else "")


@dataclass(frozen=True)
class Distribution:
    """What the tuner trains on (and, with another seed, what it is checked on)."""
    drops: Tuple[float, float] = (0.0, 0.45)           # single and double drops [m]
    steps: Tuple[int, int] = (1, 30)                   # apex of the first change
    gaps: Tuple[int, int] = (10, 40)                   # double drops: steps apart
    downhill: Tuple[float, float] = (0.10, 0.40)       # drop per step [m] (VP_B)
    downhill_steps: Tuple[int, int] = (1, 10)
    counts: Tuple[Tuple[str, int], ...] = (("single", 12), ("double", 4), ("downhill", 4))

    def sample(self, seed: int, vp: str, label: str = "") -> List[Sample]:
        """The terrains of one draw (seed, VP type, label -> always the same list). VP_A
        draws no downhill runs (the paper: VP_A downhill unstable, VP_B is its control)."""
        rng = np.random.default_rng(_seed(seed, vp, label))
        out = []
        for kind, n in self.counts:
            if n <= 0 or (kind == "downhill" and vp == "vp_a"):
                continue
            lo, hi = self.downhill if kind == "downhill" else self.drops
            # stratified heights: one in each of n equal bins, in random order
            h = lo + (hi - lo) * (rng.permutation(n) + rng.uniform(size=n)) / n
            for k in range(n):
                if kind == "single":
                    out.append(Sample("single", _int(rng, self.steps), (float(h[k]),)))
                elif kind == "double":
                    h2 = float(rng.uniform(*self.drops))
                    out.append(Sample("double", _int(rng, self.steps), (float(h[k]), h2),
                                      gap=_int(rng, self.gaps)))
                else:
                    out.append(Sample("downhill", _int(rng, self.downhill_steps), (float(h[k]),)))
        return out


def _int(rng, span) -> int:
    return int(rng.integers(span[0], span[1] + 1))


def _seed(seed: int, *parts) -> int:
    return int(hashlib.sha256(":".join(map(str, (seed,) + parts)).encode()).hexdigest()[:12], 16)


# -- the score of one run -------------------------------------------------------------------
@dataclass
class RunScore:
    cost: float
    recovered: bool
    fell: bool
    steps_to_recover: int      # -1 unless recovered
    worst_late: float          # largest normalised error after the recovery point


def errors(x_dot, mean_theta, speed: float, theta_target: float) -> np.ndarray:
    """Normalised error per step: 1 = at the 1 % speed or the 1 deg pitch bound."""
    return np.maximum(np.abs(np.asarray(x_dot) - speed) / (SPEED_TOL * speed),
                      np.abs(np.asarray(mean_theta) - theta_target) / PITCH_TOL)


class Recovery(NamedTuple):
    recovered: bool
    steps_to_recover: int      # steps after the last change until the run stays in bounds; -1 unless recovered
    worst_late: float          # largest error from the recovery point on (inf: no step there)


def recovery(err, last_change: int, hold: int, fell: bool) -> Recovery:
    """THE recovery criterion (the project's; robustness.judge and score_run both decide
    it here): the run stood, and from RECOVER_WITHIN steps after its last ground change
    (`last_change`, an apex index) every one of the next `hold` steps is within bounds,
    i.e. its error (`errors`, per valid step from step 0 on) is <= 1: the apex speed within
    1 % and the mean trunk pitch within 1 deg of the level gait. The benchmark holds
    cases.HOLD_FOR (500) steps; the tuner may score with a shorter hold (TRAIN_HOLD)."""
    err = np.asarray(err, dtype=float)
    post = err[last_change:]
    late = post[RECOVER_WITHIN:RECOVER_WITHIN + hold]
    worst = float(late.max()) if len(late) else math.inf
    if fell or len(late) < hold or not worst <= 1.0:
        return Recovery(False, -1, worst)
    bad = np.nonzero(post[:RECOVER_WITHIN + hold] > 1.0)[0]
    return Recovery(True, int(bad[-1] + 1) if len(bad) else 0, worst)


def score_run(sample: Sample, hold: int, speed: float, theta_target: float, x_dot, mean_theta,
              valid, status: str) -> RunScore:
    """A run's cost (lower is better), from its per-step apex speed, mean pitch and valid
    flags, as cases.score: a fall costs FALL_COST more the earlier it happened; a run that
    stands pays its tracking error over the RECOVER_WITHIN steps after the last change, and
    OFF_COST plus its worst late error if it has not recovered (`recovery`)."""
    valid = np.asarray(valid, dtype=bool)
    n_ok = int(valid.sum())
    n_after = sample.n_steps(hold) - sample.last_change
    fell = status in FELL
    e = errors(np.asarray(x_dot)[valid], np.asarray(mean_theta)[valid], speed, theta_target)
    rec = recovery(e, sample.last_change, hold, fell)
    if fell:
        survived = max(0, n_ok - sample.last_change) / n_after
        return RunScore(FALL_COST * (2.0 - survived), False, True, -1, rec.worst_late)
    post = e[sample.last_change:]
    track = float(np.mean(np.minimum(post[:RECOVER_WITHIN], 100.0) ** 2)) / 100.0 if len(post) else 100.0
    if rec.recovered:
        return RunScore(track + rec.steps_to_recover / RECOVER_WITHIN, True, False,
                        rec.steps_to_recover, rec.worst_late)
    return RunScore(track + OFF_COST + min(rec.worst_late, 1e3), False, False, -1, rec.worst_late)


def stop_rule(samples: Sequence[Sample], speed: float, theta_target: float, margin: int = 10):
    """A batch stop rule: a run still off target `margin` steps after its recovery point
    cannot pass; it is stopped there (its score counts it as not recovered)."""
    starts = [s.last_change + RECOVER_WITHIN for s in samples]
    return _Stop(starts, speed, theta_target, margin)


class _Stop:
    """Picklable (a process pool or Dask runs it): stop(b, rows) for batch.simulate with
    fields (apex_x_dot, mean_theta_step, valid)."""

    def __init__(self, starts, speed, theta_target, margin):
        self.starts, self.speed, self.theta, self.margin = list(starts), speed, theta_target, margin

    def bounds(self, b: int) -> StopBounds:
        """The rule for run b, as the batch kernel applies it (batch.StopBounds)."""
        return StopBounds(self.starts[b % len(self.starts)] + self.margin, self.speed,
                          self.theta, SPEED_TOL, PITCH_TOL)

    def __call__(self, b: int, rows: np.ndarray) -> bool:
        s = self.bounds(b)
        if len(rows) - 1 < s.first:
            return False
        # errors(...) > 1.0 of the latest step (the same IEEE operations, a NaN never
        # stops, as np.maximum's NaN > 1.0), called after every step of a run
        return off_bounds(rows[-1, 0].item(), rows[-1, 1].item(), s.speed, s.theta,
                          s.speed_tol, s.pitch_tol)
