"""Many scenarios at once: every run to completion, results as compact arrays.

    from tslip_vp.core.batch import simulate
    out = simulate(scenarios)                 # a list of engine.Scenario
    out.summaries[b]                          # RunSummary of run b (status, steps, ...)
    out.column("apex_x_dot")                  # [n_runs, max_rows] float array, NaN-padded
    out.results(b)                            # run b as a list of StepResult

Each run is exactly what `Engine(scenario).run()` (and the DDS node pair) gives,
bit for bit: the members of a batch go one after the other through the same
compiled code (no vectorisation across runs). With the scenarios' own VP
controllers (ground from the APEX event) and no stop rule or a `bounds` one
(`StopBounds`), the whole batch is one kernel call: `kernel.run_members` runs each
member to its end with the apex laws (`apex.apex_law`, what each run's `Controller`
calls) in its loop. Otherwise (a `controller` factory, another stop rule, ground
from the touch-downs or none) one kernel call per round of apexes (`kernel.run_batch`)
and each run's `Controller` in Python between them.

`simulate` is a plain function of picklable arguments returning a picklable
result, so a process pool or a Dask cluster can run chunks of a large set
(gait.parallel.Workers does that); `stop`, if given, must be picklable too
(a module-level function, or a functools.partial of one).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, List, Optional, Sequence

import numpy as np

from . import layout as L
from .engine import (Block, Controller, Engine, Member, Plant, RunSummary, Scenario, _NO_REC,
                     compilable, run_compiled)
from .metrics import COL, FIELDS, N_R, StepResult

# stop(b, rows) -> True ends run b after its latest step (status 'stopped'); rows are
# the run's result rows so far ([n_rows, len(fields)], columns as `fields`)
StopRule = Callable[[int, np.ndarray], bool]


@dataclass(frozen=True)
class StopBounds:
    """What a stop rule with a `bounds(b)` method returns for run b: the run stops after
    its first step with index >= first whose apex speed or mean pitch is off these
    bounds (kernel.off_bounds: |x_dot - speed| > speed_tol * speed or |mean_theta_step -
    theta| > pitch_tol; NaN never stops). The kernel applies it without calling Python;
    the rule's __call__ must decide the same (kernel.off_bounds too)."""
    first: int
    speed: float
    theta: float
    speed_tol: float
    pitch_tol: float


@dataclass
class BatchResult:
    """Per-step results of many runs. rows[b, i] is step i of run b (columns `fields`);
    run b has n_rows[b] rows: its completed steps, plus the step a fall or the
    damping limit ended (valid = 0). Rows past n_rows[b] are NaN."""
    fields: List[str]
    rows: np.ndarray             # [n_runs, max_rows, len(fields)] float64
    n_rows: np.ndarray           # [n_runs] int
    summaries: List[RunSummary]

    def __len__(self) -> int:
        return len(self.summaries)

    def column(self, name: str) -> np.ndarray:
        """One field for every run and step: [n_runs, max_rows], NaN-padded."""
        return self.rows[:, :, self.fields.index(name)]

    def results(self, b: int) -> List[StepResult]:
        """Run b as StepResult objects (needs every field)."""
        if self.fields != FIELDS:
            raise ValueError("results() needs a batch simulated with every field")
        return [StepResult.from_row(r) for r in self.rows[b, :self.n_rows[b]]]

    @staticmethod
    def concatenate(parts: Sequence["BatchResult"]) -> "BatchResult":
        """Chunks of one set of runs, in order, as one result."""
        if not parts:
            raise ValueError("no batch results to concatenate")
        fields = parts[0].fields
        width = max(p.rows.shape[1] for p in parts)
        rows = np.full((sum(len(p) for p in parts), width, len(fields)), np.nan)
        i = 0
        for p in parts:
            if p.fields != fields:
                raise ValueError("batch results with different fields")
            rows[i:i + len(p), :p.rows.shape[1]] = p.rows
            i += len(p)
        return BatchResult(fields, rows, np.concatenate([p.n_rows for p in parts]),
                           [s for p in parts for s in p.summaries])


def simulate(scenarios: Sequence[Scenario], fields: Optional[Sequence[str]] = None,
             stop: Optional[StopRule] = None,
             controller: Optional[Callable[[int, Scenario, np.ndarray], Controller]] = None
             ) -> BatchResult:
    """Run every scenario to its n_steps (or its fall, damping limit or error).

    fields: the StepResult fields to keep (default all; fewer save memory).
    stop: called after every step of every run with (run index, its rows so far);
    True ends that run there (status 'stopped').
    controller: controller(b, scenario, tick-0 observation) -> the Controller of run b
    (default: the scenario's VP controller), e.g. one that misperceives the ground.
    """
    scenarios = list(scenarios)
    fields = list(FIELDS if fields is None else fields)
    for f in fields:
        if f not in COL:
            raise ValueError(f"unknown result field {f!r}; fields: {', '.join(FIELDS)}")
    cols = np.array([COL[f] for f in fields])
    n = len(scenarios)
    if n == 0:
        return BatchResult(fields, np.zeros((0, 0, len(fields))), np.zeros(0, dtype=int), [])
    block = Block(n)
    members = []
    for b, sc in enumerate(scenarios):
        ctrl = None
        if controller is not None:
            ctrl = controller(b, sc, Plant.from_scenario(sc).observation())
        members.append(Member(sc, block, b, controller=ctrl))
    if controller is None and (stop is None or hasattr(stop, "bounds")) and all(
            compilable(m) for m in members):
        return _compiled(scenarios, members, cols, fields, stop)
    n_steps = np.array([sc.n_steps for sc in scenarios])
    rows = np.full((n, int(n_steps.max()) + 1, len(fields)), np.nan)
    done = [0] * n                        # completed steps
    n_rows = [0] * n
    n_steps = n_steps.tolist()
    status: List[Optional[str]] = [None] * n
    every = cols.tolist() == list(range(N_R))
    R = block.R                           # the result rows of the last call, the kept columns
    I = block.I
    active = I[:, L.I_ACTIVE]
    while active.any():
        block.run(_NO_REC)
        if not every:
            R = block.R[:, :, cols]
        for b in np.flatnonzero(active).tolist():
            m = members[b]
            apex, terminal, code = m.after_call()
            if apex >= 0:
                rows[b, n_rows[b]] = R[b, 0]
                n_rows[b] += 1
                done[b] += 1
                if done[b] >= n_steps[b]:
                    status[b] = "completed"
                elif stop is not None and stop(b, rows[b, :n_rows[b]]):
                    status[b] = "stopped"
                else:
                    m.command_next()
            if terminal:
                rows[b, n_rows[b]] = R[b, 1]
                n_rows[b] += 1
            if m.plant.done or status[b] is not None:
                active[b] = 0
    summaries = [m.summary(done[b], status[b]) for b, m in enumerate(members)]
    return BatchResult(fields, rows, np.array(n_rows, dtype=int), summaries)


def _compiled(scenarios, members, cols, fields, stop) -> BatchResult:
    """simulate's runs in one kernel call (engine.run_compiled): the same steps, bit for
    bit, as its loop (Member.after_call, command_next) gives."""
    n_steps = [sc.n_steps for sc in scenarios]
    bounds = None if stop is None else [stop.bounds(b) for b in range(len(members))]
    rows, n_rows, steps, status = run_compiled(members, n_steps, bounds)
    summaries = [m.summary(k, st) for m, k, st in zip(members, steps, status)]
    rows = rows if cols.tolist() == list(range(N_R)) else rows[:, :, cols]
    return BatchResult(fields, rows, n_rows, summaries)


def warm_up():
    """Load the compiled kernel now (one-step runs: a batch's, and one through the Python
    loop, as Engine.steps and a batch with a controller factory run), not in the first
    real run."""
    simulate([Scenario(n_steps=1)])
    list(Engine(Scenario(n_steps=1)).steps())
