"""The gain schedule: one controller per VP type and speed, for any ground drop.

`config/schedule.yaml` holds, per VP type, one gain set at each tabulated speed (the
tuner's 2, 3, 4, 5 m/s by default): the apex laws' gains (eq. 3's five, k_r,
k_theta_vp), the step offsets (r'_vp, theta'_vp, theta'_td) and the leg damping offset,
each a closed-form function of the perceived ground change (CONVENTIONS.md), and the
slope window of the damping law.
No gain depends on a drop height or a step index: the same set serves every drop.

Between two tabulated speeds every gain and coefficient is interpolated linearly in the
speed; the run's gait (its targets and its start) is the library's at a tabulated speed
(config/gaits.yaml) and is solved at any other (`gait`, seeded from the neighbours'
gaits), and recovery is judged against that gait. Outside the tabulated range the
schedule refuses (ScheduleError): it was tuned for none of it.

`controller(vp, speed)` is the schedule's controller for a run at that speed and
`scenario(...)` a scenario for any speed and terrain (`./tslip-vp schedule scenario`);
`./tslip-vp robustness --gains <schedule file>` measures it. The shipped file holds VP_A
and VP_B at 2-5 m/s (gait/schedule_design.py, `./tslip-vp schedule design`). It is the
default: config/default.yaml (the main job, and the base every scenario file overlays) is
its run at 5 m/s (`./tslip-vp schedule default` rewrites it from the file), `schedule
scenario` writes its run at any speed, `simulate`/`run --schedule` put any scenario on it
(`on_schedule`); a case file in config/cases/ (gains tuned for that one case) is the
exception. Measured better than the case files on every grid (results/README.md);
`./tslip-vp reproduce` marks a paper case that still needs its own gains.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Optional, Sequence, Tuple

import numpy as np
import yaml

from ..core.engine import Scenario
from ..core.params import (LAW_GAINS, ApexState, ControllerParams, ModelParams, ParameterError,
                           SimParams)
from ..core.terrain import Terrain
from .fixed_point import NoGait
from .library import GAITS_FILE, gait_key, gait_record, level_gait, load_library

ROOT = Path(__file__).resolve().parents[2]
SCHEDULE_FILE = ROOT / "config" / "schedule.yaml"
# format 2 adds a section's slope_estimate and the function theta_td_slope_offset, format 3
# a set's slope_gains and the function leg_damping_drop_offset (older files, and sets
# without them, are read with their defaults: 'mean', zero)
FORMAT = "tslip_vp gain schedule 3"
FORMATS = ("tslip_vp gain schedule 1", "tslip_vp gain schedule 2", FORMAT)
FUNCTIONS = ("r_vp_offset", "theta_vp_offset", "theta_td_offset", "leg_damping_offset",
             "theta_td_slope_offset", "leg_damping_drop_offset")
# functions a file may leave out (zero)
OPTIONAL_FUNCTIONS = ("theta_td_slope_offset", "leg_damping_drop_offset")
SPEED_EPS = 1e-9


class ScheduleError(ValueError):
    """A schedule file that cannot be used, or a speed it does not cover."""


@dataclass(frozen=True)
class GainSet:
    """The gains of one VP type at one speed."""
    speed: float
    gains: Dict[str, float]                              # LAW_GAINS
    functions: Dict[str, Tuple[float, float, float]]     # FUNCTIONS' coefficients
    # the law gains' change at 40 cm per step of slope estimate (ControllerParams.slope_gains)
    slope_gains: Tuple[float, ...] = (0.0,) * len(LAW_GAINS)

    def as_dict(self) -> dict:
        """The set as the file holds it (slope_gains left out when zero: a set without)."""
        d = {"speed": self.speed, **{k: float(self.gains[k]) for k in LAW_GAINS},
             **{k: [float(v) for v in self.functions[k]] for k in FUNCTIONS}}
        if any(self.slope_gains):
            d["slope_gains"] = [float(v) for v in self.slope_gains]
        return d

    def params(self, vp: str, slope_window: int, slope_estimate: str) -> ControllerParams:
        """The controller these gains make (targets still the defaults: put them on a gait
        with cases.on_gait)."""
        return ControllerParams(vp_type=vp, **self.gains, **self.functions,
                                slope_gains=self.slope_gains, slope_window=slope_window,
                                slope_estimate=slope_estimate)


@dataclass(frozen=True)
class Schedule:
    """Gain sets per VP type (sorted by speed), each type's slope window and estimate."""
    sets: Dict[str, Tuple[GainSet, ...]]
    slope_window: Dict[str, int]
    tuning: dict = field(default_factory=dict)           # provenance; never read back as gains
    slope_estimate: Dict[str, str] = field(default_factory=dict)   # default 'mean'
    # per VP type, the offsets between two tabulated speeds: 'interpolate' (default) or
    # 'design' (re-solved on that speed's gait with the interpolated law gains,
    # schedule_design.offsets_at: VP_A's deadbeat offsets are not linear in the speed)
    offsets_between: Dict[str, str] = field(default_factory=dict)

    def provenance(self, vp: str) -> dict:
        """How vp's section was made: tuning.<vp> (each VP type's section is made on its
        own), else the file's whole tuning section (a schedule tuned in one run)."""
        own = self.tuning.get(vp)
        return own if isinstance(own, dict) else self.tuning

    def speeds(self, vp: str) -> Tuple[float, ...]:
        return tuple(s.speed for s in self._sets(vp))

    def _sets(self, vp: str) -> Tuple[GainSet, ...]:
        if vp not in self.sets:
            raise ScheduleError(f"the schedule has no gains for {vp} (it has "
                                f"{', '.join(sorted(self.sets)) or 'none'})")
        return self.sets[vp]

    def gain_set(self, vp: str, speed: float) -> GainSet:
        """The gains at `speed`: a tabulated set, or the linear interpolation of the two
        tabulated speeds around it."""
        sets = self._sets(vp)
        lo, hi = sets[0].speed, sets[-1].speed
        if not (isinstance(speed, (int, float)) and math.isfinite(speed)) or \
                not lo - SPEED_EPS <= speed <= hi + SPEED_EPS:
            raise ScheduleError(f"the schedule covers {vp} at {lo:g}-{hi:g} m/s, not {speed!r} m/s")
        for s in sets:
            if abs(s.speed - speed) <= SPEED_EPS:
                return s
        j = next(k for k, s in enumerate(sets) if s.speed > speed)
        a, b = sets[j - 1], sets[j]
        w = (speed - a.speed) / (b.speed - a.speed)
        mix = lambda x, y: (1.0 - w) * x + w * y
        g = GainSet(float(speed), {k: mix(a.gains[k], b.gains[k]) for k in LAW_GAINS},
                    {k: tuple(mix(x, y) for x, y in zip(a.functions[k], b.functions[k]))
                     for k in FUNCTIONS},
                    tuple(mix(x, y) for x, y in zip(a.slope_gains, b.slope_gains)))
        if self.offsets_between.get(vp) == "design":
            from .schedule_design import offsets_at
            g = offsets_at(vp, g)
        return g

    def gains(self, vp: str, speed: float) -> ControllerParams:
        """The schedule's controller gains at `speed` (targets still the defaults: put them
        on the run's gait with cases.on_gait, or use `controller`)."""
        return self.gain_set(vp, speed).params(vp, self.slope_window[vp],
                                               self.slope_estimate.get(vp, "mean"))

    def controller(self, vp: str, speed: float, gait: Optional[dict] = None) -> ControllerParams:
        """The controller for a run at `speed` on `gait` (a library record; default: the
        library's or the solved gait at that speed)."""
        from .cases import on_gait
        gains = self.gains(vp, speed)       # first: a speed outside the schedule is refused
        try:
            gait = gait if gait is not None else gait_at(vp, speed)
        except NoGait as e:
            raise ScheduleError(f"{e}: the schedule has no gait to run on") from e
        return on_gait(gains, gait)

    def with_set(self, vp: str, new: GainSet) -> "Schedule":
        """This schedule with `new` in place of the set at its speed (or added)."""
        sets = [s for s in self.sets.get(vp, ()) if abs(s.speed - new.speed) > SPEED_EPS]
        out = dict(self.sets)
        out[vp] = tuple(sorted(sets + [new], key=lambda s: s.speed))
        return dataclasses.replace(self, sets=out)


def gain_set_of(cp: ControllerParams, speed: float) -> GainSet:
    """The gain set a controller carries (its targets are not part of it)."""
    return GainSet(float(speed), {k: float(getattr(cp, k)) for k in LAW_GAINS},
                   {k: tuple(float(v) for v in getattr(cp, k)) for k in FUNCTIONS},
                   tuple(float(v) for v in cp.slope_gains))


# -- file -------------------------------------------------------------------------------
def load_schedule(path=SCHEDULE_FILE) -> Schedule:
    """Read and check a schedule file: every gain a finite number, every function three
    coefficients, the speeds strictly increasing; a clear error otherwise."""
    path = Path(path)
    if not path.is_file():
        raise ScheduleError(f"schedule file {str(path)!r} does not exist")
    try:
        doc = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise ScheduleError(f"schedule file {str(path)!r} is not valid YAML: {e}") from None
    if not isinstance(doc, dict) or doc.get("format") not in FORMATS:
        raise ScheduleError(f"{str(path)!r} is not a gain schedule (no 'format: {FORMAT}')")
    sets, windows, estimates, between = {}, {}, {}, {}
    for vp in ("vp_a", "vp_b"):
        if vp not in doc:
            continue
        sec = doc[vp]
        where = f"{path.name}: {vp}"
        try:
            cp0 = ControllerParams(slope_window=sec.get("slope_window", 1),
                                   slope_estimate=sec.get("slope_estimate", "mean"))
            windows[vp], estimates[vp] = cp0.slope_window, cp0.slope_estimate
            between[vp] = sec.get("offsets_between", "interpolate")
            if between[vp] not in ("interpolate", "design"):
                raise ScheduleError(f"{where}: offsets_between {between[vp]!r} is not "
                                    "'interpolate' or 'design'")
            rows = []
            for e in sec["gains"]:
                unknown = sorted(set(e) - {"speed", *LAW_GAINS, *FUNCTIONS, "slope_gains"})
                if unknown:
                    raise ScheduleError(f"{where}: unknown gain {', '.join(map(repr, unknown))}")
                missing = [k for k in ("speed", *LAW_GAINS, *FUNCTIONS)
                           if k not in e and k not in OPTIONAL_FUNCTIONS]
                if missing:
                    raise ScheduleError(f"{where} at {e.get('speed')!r} m/s: missing "
                                        f"{', '.join(missing)}")
                # ControllerParams checks every value (finite, three coefficients, k_r ...)
                cp = ControllerParams(vp_type=vp, **{k: e[k] for k in (*LAW_GAINS, *FUNCTIONS,
                                                                       "slope_gains") if k in e})
                speed = e["speed"]
                if isinstance(speed, bool) or not isinstance(speed, (int, float)) \
                        or not math.isfinite(speed) or speed <= 0:
                    raise ScheduleError(f"{where}: speed {speed!r} is not a positive number")
                rows.append(gain_set_of(cp, float(speed)))
        except (TypeError, KeyError, AttributeError) as e:
            raise ScheduleError(f"{where}: malformed ({e})") from None
        except ParameterError as e:
            raise ScheduleError(f"{where}: {e}") from None
        speeds = [r.speed for r in rows]
        if not rows or any(b <= a for a, b in zip(speeds, speeds[1:])):
            raise ScheduleError(f"{where}: speeds {speeds} must be one or more, increasing")
        sets[vp] = tuple(rows)
    if not sets:
        raise ScheduleError(f"{str(path)!r} holds no gains (sections vp_a, vp_b)")
    return Schedule(sets, windows, doc.get("tuning") or {}, estimates,
                    {vp: b for vp, b in between.items() if b != "interpolate"})


def save_schedule(s: Schedule, path=SCHEDULE_FILE, header: str = "") -> Path:
    doc = {"format": FORMAT}
    for vp in sorted(s.sets):
        doc[vp] = {"slope_window": int(s.slope_window[vp]),
                   "slope_estimate": s.slope_estimate.get(vp, "mean"),
                   "gains": [g.as_dict() for g in s.sets[vp]]}
        if s.offsets_between.get(vp, "interpolate") != "interpolate":
            doc[vp]["offsets_between"] = s.offsets_between[vp]
    if s.tuning:
        doc["tuning"] = s.tuning
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text((header.rstrip() + "\n" if header else "")
                   + yaml.safe_dump(doc, sort_keys=False, width=100))
    tmp.replace(path)
    return path


def is_schedule_file(path) -> bool:
    """A YAML file whose `format` is the schedule's (a scenario file has none)."""
    path = Path(path)
    if not path.is_file():
        return False
    try:
        doc = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError):
        return False
    return isinstance(doc, dict) and doc.get("format") in FORMATS


_SHIPPED: Dict[str, Schedule] = {}


def shipped(path=SCHEDULE_FILE) -> Schedule:
    """The schedule of a file, read once per process."""
    key = str(Path(path).resolve())
    if key not in _SHIPPED:
        _SHIPPED[key] = load_schedule(path)
    return _SHIPPED[key]


# -- gaits between the tabulated speeds ---------------------------------------------------
_GAITS: Dict[str, dict] = {}


def gait_at(vp: str, speed: float, lib: Optional[dict] = None, progress=None) -> dict:
    """The level gait record at `speed`: the library's, else solved now (the sampled
    periodic gait with the paper's duty factor and our damping fraction, like the
    library's), seeded from the library's gaits at the neighbouring speeds; kept per
    process."""
    lib = load_library(GAITS_FILE) if lib is None else lib
    key = gait_key(vp, speed)
    if key in lib:
        return lib[key]
    if key not in _GAITS:
        t0 = time.time()
        try:
            g, cond = level_gait(vp, speed, SimParams(), guess=neighbour_guess(lib, vp, speed))
        except NoGait as e:
            raise NoGait(f"no level {vp} gait at {speed:g} m/s ({e})") from e
        _GAITS[key] = gait_record(g, cond)
        if progress is not None:
            progress(f"solved the level gait {key}: c = {g.model.c:.0f}, duty "
                     f"{g.duty_factor:.3f}, residual {g.residual:.1e} ({time.time() - t0:.1f} s)")
    return _GAITS[key]


def neighbour_guess(lib: dict, vp: str, speed: float) -> Optional[list]:
    """The solver's start at `speed`: the library's level gaits of the two nearest speeds,
    interpolated (y, theta, theta_dot, theta_td, c / 1000[, theta_vp]); None if the library
    has no level gait of this VP type."""
    recs = sorted((r for r in lib.values() if isinstance(r, dict) and r.get("vp_type") == vp
                   and r.get("drop", 1.0) == 0.0 and "initial" in r), key=lambda r: r["speed"])
    if not recs:
        return None
    sp = np.array([r["speed"] for r in recs])

    def at(f):
        return float(np.interp(speed, sp, [f(r) for r in recs]))
    guess = [at(lambda r: r["initial"]["y"]), at(lambda r: r["initial"]["theta"]),
             at(lambda r: r["initial"]["theta_dot"]), at(lambda r: r["theta_td"]),
             at(lambda r: r["c"]) / 1000.0]
    if vp == "vp_a":
        guess.append(at(lambda r: r["theta_vp"]))
    return guess


def scenario(vp: str, speed: float, terrain: Terrain, n_steps: int,
             schedule: Optional[Schedule] = None, gait: Optional[dict] = None) -> Scenario:
    """A run at `speed` over `terrain`, started on the level gait, with the schedule's
    controller (default: the shipped schedule)."""
    schedule = schedule if schedule is not None else shipped()
    gait = gait if gait is not None else gait_at(vp, speed)
    return Scenario(model=ModelParams(c=gait["c"]), sim=SimParams(), terrain=terrain,
                    initial=ApexState(**gait["initial"]),
                    controller=schedule.controller(vp, speed, gait), n_steps=n_steps)


# what a schedule sets of a controller (on_schedule keeps every other setting of it)
SCHEDULE_FIELDS = LAW_GAINS + FUNCTIONS + ("slope_gains", "slope_window", "slope_estimate", "r_vp",
                                           "theta_vp", "theta_td", "xdot_des", "theta_des")


def on_schedule(sc: Scenario, schedule: Optional[Schedule] = None) -> Scenario:
    """sc with the schedule's controller (default: the shipped one) at its target speed
    (controller.xdot_des) on the level gait of that speed: the gains, offset functions, slope
    law and the gait's targets; the plant and the controller's other settings (ground
    input, law readings) are sc's. ScheduleError if the schedule does not cover the speed."""
    schedule = schedule if schedule is not None else shipped()
    cp = sc.controller
    new = schedule.controller(cp.vp_type, cp.xdot_des)
    return dataclasses.replace(sc, controller=dataclasses.replace(
        cp, **{k: getattr(new, k) for k in SCHEDULE_FIELDS}))
