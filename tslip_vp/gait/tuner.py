"""Gain tuning on the nonlinear closed loop: CMA-ES per case, seeded and resumable.

For each case the search runs over the case's gains (eq. 3's five, k_r, k_theta_vp
and, for step-downs, the offsets r'_vp, theta'_vp), in scaled units, starting
from a linear design (small gains minimising the linearised closed-loop spectral
radius). The objective (cases.evaluate) simulates the case in-process with the
sampled hip law at the controller rate and adds a penalty when the linearised
spectral radius reaches 1. Cases of one (VP, speed) are tuned in order of
height, each starting from the previous result; these chains run in parallel
on a local process pool, or on a Dask cluster (`scheduler=` its address).

The result of a case is a ROS parameter file config/cases/<case>.yaml that the
nodes load as it is, with its provenance (seed, objective, versions, git revision).
A checkpoint after every generation (runs/tune/<case>.json: the populations and
costs so far, plain data) lets a run resume where it stopped.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import platform
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from .. import __version__
from ..core.params import SimParams
from .cases import EXTENSION_GAINS, Case, Outcome, evaluate, scenario_for
from .library import GAITS_FILE, gait_key, load_library

ROOT = Path(__file__).resolve().parents[2]
CASES_DIR = ROOT / "config" / "cases"
RUNS_DIR = ROOT / "runs" / "tune"
# search scale of each gain (one CMA-ES unit)
SCALE = {"k_y": 0.1, "k_xdot0": 0.03, "k_xdot": 0.08, "k_theta": 0.02, "k_theta_bar": 0.03,
         "k_r": 0.03, "k_theta_vp": 0.03, "r_vp_offset": 0.03, "theta_vp_offset": 0.03,
         "theta_td_offset": 0.02, "leg_damping_offset": 1000.0}
SIGMA0 = 0.3              # CMA-ES initial step size, in search units
OBJECTIVE = ("cases.evaluate: fall -> 1e4 + 1e4 (1 - fraction of the run survived); else "
             "mean(min(e,100)^2 over the 50 steps after the drop)/100 + (not recovered: 100 + "
             "worst error after step 50) + steps_to_recover/50, with e = max(|dxdot|/1 %, "
             "|dtheta_mean|/1 deg); + 1e3 max(0, rho_linear - 0.99)")


def gait_of(rec: dict):
    """A fixed_point.Gait from a library record (for the linearisation)."""
    from ..core.apex import Command
    from ..core.params import ApexState, ModelParams
    from ..core import layout as L
    from .fixed_point import Gait
    frame = L.FRAME_BODY if rec["vp_type"] == "vp_a" else L.FRAME_WORLD
    return Gait(rec["vp_type"], rec["speed"], rec["drop"], ApexState(**rec["initial"]),
                Command(0, rec["theta_td"], rec["r_vp"], rec["theta_vp"], frame),
                ModelParams(c=rec["c"]), rec["residual"], None)


class CaseTuner:
    """CMA-ES on one case. `run()` tunes, checkpointing every generation."""

    def __init__(self, case: Case, lib: dict, seed: int, sim: SimParams = SimParams(),
                 generations: int = 40, popsize: int = 12, x0: Optional[Dict[str, float]] = None,
                 log=print, extended: bool = False):
        from .linear import linearise
        from .cases import target_record
        self.case, self.lib, self.sim = case, lib, sim
        self.seed = seed
        self.generations, self.popsize = generations, popsize
        self.names = list(case.gains) + (list(EXTENSION_GAINS) if extended else [])
        self.extended = extended
        self.scale = np.array([SCALE[n] for n in self.names])
        self.log = log
        self.lin = linearise(gait_of(target_record(case, lib)), sim)
        self.x0 = np.array([(x0 or {}).get(n, 0.0) for n in self.names]) / self.scale

    def gains(self, u) -> Dict[str, float]:
        g = {n: float(v) for n, v in zip(self.names, np.asarray(u) * self.scale)}
        g["k_r"] = abs(g.get("k_r", 0.0))        # eq. 4a: k_r >= 0
        if "leg_damping_offset" in g:
            g["leg_damping_offset"] = abs(g["leg_damping_offset"])  # damping only goes up
        return g

    def rho(self, gains: Dict[str, float]) -> float:
        from .cases import controller_for
        from .linear import spectral_radius
        return spectral_radius(self.lin, controller_for(self.case, self.lib, gains))

    def objective(self, u) -> float:
        g = self.gains(u)
        return evaluate(self.case, self.lib, g, rho=self.rho(g), sim=self.sim).cost

    def header(self) -> dict:
        """What a checkpoint must have been written for: the same search, the same start."""
        return search_header({"case": self.case.name, "names": self.names}, self.x0,
                             self.seed, self.popsize)

    def run(self, checkpoint: Optional[Path] = None) -> dict:
        """Tune for up to `generations` generations (fewer if CMA-ES stops or the case is
        recovered and no longer improving), writing `checkpoint` after every generation
        (cma_search: a resumed run continues as if it had never stopped)."""
        header = {"case": self.case.name, "names": self.names}
        best, history, gen = cma_search(
            lambda pop: [float(self.objective(u)) for u in pop], self.x0, self.seed,
            self.popsize, self.generations, header, checkpoint, log=self.log,
            label=self.case.name)
        best_g = self.gains(best[1])
        out = evaluate(self.case, self.lib, best_g, rho=self.rho(best_g), sim=self.sim, full=True)
        return {"case": self.case.name, "gains": best_g, "cost": out.cost,
                "extended": self.extended,
                "recovered": out.recovered, "steps_to_recover": out.steps_to_recover,
                "status": out.status, "rho": self.rho(best_g), "generations": gen,
                "evaluations": gen * self.popsize, "history": history, "seed": self.seed}


def new_optimiser(x0, seed: int, popsize: int):
    """CMA-ES drawing from its own RandomState(seed): the same samples as cma's `seed`
    option (which seeds numpy's global generator), but nothing else in the process
    (an objective, a library) can shift them, so a replay gives the same populations."""
    import cma
    rng = np.random.RandomState(seed)
    return cma.CMAEvolutionStrategy(x0, SIGMA0, {"randn": rng.randn, "popsize": popsize,
                                                 "verbose": -9})


def search_header(what: dict, x0, seed: int, popsize: int) -> dict:
    """A checkpoint's header: what is searched (`what`), from where, with which draws."""
    return dict({"format": CHECKPOINT_FORMAT}, **what, seed=seed, popsize=popsize,
                sigma0=SIGMA0, x0=[float(v) for v in np.asarray(x0, dtype=float)])


def cma_search(costs, x0, seed: int, popsize: int, generations: int, header: dict,
               checkpoint: Optional[Path] = None, log=print, label: str = "",
               converged=None):
    """CMA-ES from x0 (search units) for up to `generations` generations of `popsize`;
    costs(population) -> one cost per member. Returns ((best cost, best x), the best cost
    of each generation, generations run). Stops early when CMA-ES stops or
    converged(best, history) holds (default: `converged` below).

    `checkpoint` is written after every generation: the search's header and every
    generation's population and costs, JSON data. Resuming replays those generations
    through a fresh optimiser (their populations must come out exactly as recorded;
    their costs are not recomputed), so a resumed run continues as if it had never
    stopped, to the number of generations asked for now.
    """
    converged = globals()["converged"] if converged is None else converged
    x0 = np.asarray(x0, dtype=float)
    header = search_header(header, x0, seed, popsize)
    es = new_optimiser(x0, seed, popsize)
    done: List[dict] = []                  # per generation: population "x", costs "f"
    best, history = (float("inf"), [float(v) for v in x0]), []
    if checkpoint is not None:
        old = Path(checkpoint).with_suffix(".pkl")
        if old.exists() and old != Path(checkpoint):
            log(f"{label}: ignoring {old} (a pickle checkpoint of an older version: pickle "
                "can run code, it is never loaded)")
        if Path(checkpoint).exists():
            done = read_checkpoint(Path(checkpoint), header)
            log(f"{label}: resuming after generation {len(done)}")
    replay = done[:generations]
    t0 = time.time()
    gen = 0
    while gen < generations and not es.stop() and not converged(best, history):
        pop = es.ask()
        if gen < len(replay):
            if not np.array_equal(np.asarray(pop), np.asarray(replay[gen]["x"])):
                raise CheckpointError(
                    f"{checkpoint}: generation {gen + 1} does not replay as recorded (written "
                    "by another version of cma or numpy?); delete it to start this search over.")
            cs = list(replay[gen]["f"])
        else:
            cs = [float(c) for c in costs(pop)]
        es.tell(pop, cs)
        j = int(np.argmin(cs))
        if cs[j] < best[0]:
            best = (float(cs[j]), [float(v) for v in pop[j]])
        history.append(float(min(cs)))
        gen += 1
        if gen <= len(replay):
            continue
        done.append({"x": [[float(v) for v in u] for u in pop], "f": cs})
        if checkpoint is not None:
            write_checkpoint(Path(checkpoint), dict(header, generations=done))
        log(f"{label}: gen {gen:3d}  best {best[0]:10.3f}  this gen {min(cs):10.3f}  "
            f"({time.time() - t0:6.1f} s)")
    return best, history, gen


def converged(best, history) -> bool:
    """Recovered (cost < 1) and no better over the last 5 generations: stop early."""
    return best[0] < 1.0 and len(history) >= 5 and min(history[-5:]) >= best[0] - 1e-3


class CheckpointError(ValueError):
    """A checkpoint that is not one, or was written for another search."""


CHECKPOINT_FORMAT = "tslip_vp tuner checkpoint 1"


def write_checkpoint(path: Path, doc: dict) -> None:
    """JSON (floats written exactly), replaced atomically: never a half-written checkpoint."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        json.dump(doc, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def checkpoint_start(path: Path) -> Optional[np.ndarray]:
    """The start point x0 a checkpoint was written from (None: no usable checkpoint; run()
    then refuses a file that is there but is not one)."""
    try:
        x0 = json.loads(path.read_bytes()).get("x0")
        return np.array([float(v) for v in x0])
    except (OSError, ValueError, TypeError, AttributeError):
        return None


def read_checkpoint(path: Path, header: dict) -> List[dict]:
    """The generations of a checkpoint written for `header`'s search; plain JSON data only
    (nothing in the file is ever executed), checked field by field."""
    try:
        doc = json.loads(path.read_bytes())
    except (UnicodeDecodeError, ValueError) as e:
        raise CheckpointError(f"{path}: not a tuner checkpoint (not JSON: {e}).") from None
    if not isinstance(doc, dict) or doc.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path}: not a tuner checkpoint (no format {CHECKPOINT_FORMAT!r}).")
    for k, want in header.items():
        if doc.get(k) != want:
            raise CheckpointError(
                f"{path}: written for another search ({k} {doc.get(k)!r}, this run {want!r}); "
                "delete it to start this case over.")
    gens = doc.get("generations")
    n = header["popsize"]
    ok = isinstance(gens, list) and all(
        isinstance(g, dict) and set(g) == {"x", "f"} and isinstance(g["x"], list)
        and isinstance(g["f"], list) and len(g["x"]) == len(g["f"]) == n
        and all(isinstance(u, list) and len(u) == len(header["names"])
                and all(type(v) is float for v in u) for u in g["x"])
        and all(type(v) is float for v in g["f"]) for g in gens)
    if not ok:
        raise CheckpointError(f"{path}: not a tuner checkpoint (malformed 'generations').")
    return gens


def case_seed(seed: int, case: Case) -> int:
    return int(hashlib.sha256(f"{seed}:{case.name}".encode()).hexdigest()[:8], 16)


def git_revision() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def provenance(result: dict, generations: int, popsize: int) -> dict:
    import cma
    import numba
    import scipy
    return {"tool": "tslip_vp.gait.tuner (CMA-ES)", "objective": OBJECTIVE,
            "seed": result["seed"], "generations": result["generations"],
            "evaluations": result["evaluations"], "popsize": popsize,
            "max_generations": generations, "cost": result["cost"],
            "recovered": result["recovered"], "steps_to_recover": result["steps_to_recover"],
            "rho_linear": result["rho"], "tslip_vp": __version__, "git_revision": git_revision(),
            "python": platform.python_version(), "numpy": np.__version__,
            "numba": numba.__version__, "scipy": scipy.__version__, "cma": cma.__version__,
            "gaits": str(GAITS_FILE.relative_to(ROOT))}


def write_case_config(case: Case, lib: dict, result: dict, generations: int, popsize: int,
                      out_dir: Path = CASES_DIR) -> Path:
    from ..config import write_scenario
    sc = scenario_for(case, lib, result["gains"])
    prov = provenance(result, generations, popsize)
    out_dir.mkdir(parents=True, exist_ok=True)
    header = (f"# {case.name}: {case.kind.replace('_', '-')} of {case.height * 100:.0f} cm at "
              f"{case.speed:.0f} m/s with {case.vp_type.upper()}; gains tuned by CMA-ES.\n"
              f"# Rerun: ./tslip-vp simulate {os.path.relpath(out_dir / (case.name + '.yaml'), ROOT)}"
              f"   (over DDS: ./tslip-vp run <this file>)\n"
              "# The 'tuning' section is provenance: no node reads it.\n")
    path = out_dir / f"{case.name}.yaml"
    write_scenario(sc, path, header=header)
    import yaml
    with open(path, "a") as f:
        f.write(yaml.safe_dump({"tuning": {"ros__parameters": prov}}, sort_keys=False))
    return path


def tune_chain(cases: Sequence[Case], seed: int, generations: int, popsize: int,
               gaits_file: str = str(GAITS_FILE), out_dir: str = str(CASES_DIR),
               runs_dir: str = str(RUNS_DIR)) -> List[dict]:
    """Tune cases in order, each starting from the previous best (one worker)."""
    lib = load_library(gaits_file)
    results, prev = [], None
    log = lambda msg: print(msg, flush=True)
    for case in cases:
        t0 = time.time()
        res = None
        try:
            from .cases import target_record
            target_record(case, lib)
        except KeyError as e:
            log(f"{case.name}: skipped, {e.args[0]}")
            results.append({"case": case.name, "recovered": False, "skipped": e.args[0],
                            "steps_to_recover": -1, "cost": float("inf"), "rho": float("nan"),
                            "wall_s": 0.0, "extended": False})
            continue
        # the paper's structure first; the extension only where that fails
        for extended in ((False, True) if case.kind == "step_down" else (False,)):
            for attempt in range(3):
                tuner = CaseTuner(case, lib, case_seed(seed + 1000 * attempt, case),
                                  generations=generations, popsize=popsize, log=log,
                                  extended=extended)
                tag = f"{case.name}{'+ext' if extended else ''}{'.r%d' % attempt if attempt else ''}"
                ck = Path(runs_dir) / f"{tag}.json"
                # a resumed case keeps the start its checkpoint was written from
                x0 = checkpoint_start(ck)
                tuner.x0 = x0 if x0 is not None else start_point(
                    tuner, prev if attempt == 0 else None)
                r = tuner.run(ck)
                if res is None or r["cost"] < res["cost"]:
                    res = r
                if r["recovered"]:
                    break
            if res["recovered"]:
                break
        res["wall_s"] = time.time() - t0
        write_case_config(case, lib, res, generations, popsize, Path(out_dir))
        log(f"{case.name}: {'RECOVERED' if res['recovered'] else 'not recovered'}"
            f"{' (with the extension)' if res['extended'] else ''} "
            f"(cost {res['cost']:.3f}, {res['steps_to_recover']} steps, rho {res['rho']:.3f}, "
            f"{res['wall_s']:.0f} s)")
        results.append(res)
        prev = res["gains"]
    return results


def start_point(tuner: "CaseTuner", prev: Optional[Dict[str, float]]) -> np.ndarray:
    """The better of the previous case's gains and a fresh linear design."""
    cands = [linear_design(tuner)]
    if prev is not None:
        cands.append(np.array([prev.get(n, 0.0) for n in tuner.names]) / tuner.scale)
    costs = [tuner.objective(u) for u in cands]
    return cands[int(np.argmin(costs))]


def linear_design(tuner: CaseTuner, n_samples: int = 3000, n_try: int = 16) -> np.ndarray:
    """A starting point: of random gain sets (seeded), the n_try with the smallest
    linearised spectral radius are simulated, and the best of those is kept."""
    rng = np.random.default_rng(tuner.seed)
    cands = rng.normal(0.0, 2.0, (n_samples, len(tuner.names)))
    rhos = np.array([tuner.rho(tuner.gains(u)) for u in cands])
    order = np.argsort(rhos)[:n_try]
    costs = [tuner.objective(cands[i]) for i in order]
    j = int(np.argmin(costs))
    tuner.log(f"{tuner.case.name}: start from rho {rhos[order[j]]:.3f}, cost {costs[j]:.3f}")
    return cands[order[j]]


def chains(cases: Sequence[Case]) -> List[List[Case]]:
    by = {}
    for c in cases:
        by.setdefault((c.kind, c.vp_type, c.speed), []).append(c)
    return [sorted(v, key=lambda c: c.height) for v in by.values()]


def tune(cases: Sequence[Case], seed: int = 1, generations: int = 40, popsize: int = 12,
         workers: Optional[int] = None, scheduler: Optional[str] = None,
         gaits_file: str = str(GAITS_FILE), out_dir: str = str(CASES_DIR),
         runs_dir: str = str(RUNS_DIR)) -> List[dict]:
    """Tune every case: chains in parallel on a process pool or a Dask cluster."""
    groups = chains(cases)
    args = [(g, seed, generations, popsize, str(gaits_file), str(out_dir), str(runs_dir))
            for g in groups]
    if scheduler:
        from distributed import Client
        with Client(scheduler) as client:
            futs = [client.submit(tune_chain, *a, pure=False) for a in args]
            return [r for f in futs for r in f.result()]
    workers = workers or os.cpu_count() or 1
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futs = [pool.submit(tune_chain, *a) for a in args]
        return [r for f in futs for r in f.result()]
