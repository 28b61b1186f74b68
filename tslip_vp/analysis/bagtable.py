"""A recorded bag -> the per-step table (StepResult rows, CSV) and the run's time series.

Messages are decoded with the definitions stored in the bag itself (mcap_ros2's
ros2msg parser), so a bag from another machine or an older message version
reads without the installed tslip_vp_msgs. Topics are found by type; a bag
holding several simulations (namespaces) needs `namespace` to pick one.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from ..bag import Bag, BagError, open_bag
from ..config import section
from ..core.metrics import FIELDS, StepResult

STATE = "tslip_vp_msgs/msg/State"
CONTACT = "tslip_vp_msgs/msg/ContactEvent"
SUMMARY = "tslip_vp_msgs/msg/StepSummary"
TOUCHDOWN = "tslip_vp_msgs/msg/TouchdownCommand"
STATUS = "tslip_vp_msgs/msg/EpisodeStatus"
STATE_FIELDS = ("x", "y", "x_dot", "y_dot", "theta", "theta_dot", "foot_x", "foot_y",
                "leg_length", "leg_length_dot", "leg_angle", "leg_force", "grf_x", "grf_y",
                "hip_torque", "ground_height")
# ContactEvent.type
TOUCHDOWN_EV, TAKEOFF_EV, APEX_EV, FALL_EV, DAMPING_EV = 0, 1, 2, 3, 4


def _decoder(bag: Bag, topic: str):
    from mcap_ros2._dynamic import generate_dynamic
    t = bag.topics[topic]
    try:
        return generate_dynamic(t.type, t.definition)[t.type]
    except Exception as e:  # a schema the parser cannot read
        raise BagError(f"cannot decode {topic} ({t.type}) with the definition stored in the "
                       f"bag: {e}") from None


def _namespace(topic: str) -> str:
    return topic.rsplit("/", 1)[0]


def topic_of(bag: Bag, type_name: str, namespace: Optional[str] = None,
             required: bool = False) -> Optional[str]:
    """The topic of type_name (in namespace, if given); None if the bag has none."""
    names = sorted(n for n, t in bag.topics.items() if t.type == type_name
                   and (namespace is None or _namespace(n) == namespace.rstrip("/")))
    if len(names) > 1:
        spaces = ", ".join(sorted({_namespace(n) or "/" for n in names}))
        raise BagError(f"{bag.path} holds {type_name} on {len(names)} topics "
                       f"({', '.join(names)}): choose a namespace ({spaces}).")
    if not names:
        if required:
            where = f" under {namespace}" if namespace else ""
            raise BagError(f"{bag.path} has no {type_name} topic{where}.")
        return None
    return names[0]


def decoded(bag: Bag, topic: Optional[str]):
    """Yield (log_time_ns, message) of a topic, decoded; nothing if topic is None."""
    if topic is None:
        return
    dec = _decoder(bag, topic)
    for _, _, log_time, data in bag.messages(topic):
        try:
            yield log_time, dec(data)
        except Exception as e:
            raise BagError(f"a message on {topic} at {log_time / 1e9:.6f} s cannot be decoded: "
                           f"{e}") from None


def summary_to_result(m) -> StepResult:
    kw = {f: getattr(m, f) for f in FIELDS}
    kw["step"], kw["valid"], kw["takeoff_reason"] = int(m.step), bool(m.valid), int(m.takeoff_reason)
    for f in FIELDS:
        if f not in ("step", "valid", "takeoff_reason"):
            kw[f] = float(kw[f])
    return StepResult(**kw)


def step_results(bag, namespace: Optional[str] = None) -> List[StepResult]:
    """The per-step table of a bag, in step order (one row per step; a repeat replaces)."""
    bag = open_bag(bag) if not isinstance(bag, Bag) else bag
    topic = topic_of(bag, SUMMARY, namespace, required=True)
    rows: Dict[int, StepResult] = {}
    for _, m in decoded(bag, topic):
        r = summary_to_result(m)
        rows[r.step] = r
    return [rows[k] for k in sorted(rows)]


@dataclass
class Event:
    type: int
    reason: int
    step: int
    tick: int
    time: float
    x: float
    y: float
    grf_x: float
    grf_y: float
    foot_x: float
    foot_y: float


@dataclass
class RunData:
    """What the figures need from one simulation in a bag."""
    bag: Bag
    namespace: str
    states: Dict[str, np.ndarray]          # t, tick, step, phase and STATE_FIELDS, per message
    events: List[Event]
    steps: List[StepResult]
    commands: Dict[int, dict]              # step -> theta_td, r_vp, theta_vp, vp_frame, tick
    status: Optional[dict]                 # the last EpisodeStatus (status, reason, final, ...)
    config: Optional[dict]                 # the scenario document from the provenance
    notes: List[str] = field(default_factory=list)

    @property
    def has_states(self) -> bool:
        return len(self.states.get("t", ())) > 0

    def model(self, key: str, default: float) -> float:
        try:
            return float(section(self.config, "/**")["model"][key])
        except (TypeError, KeyError, ValueError):
            return default

    @property
    def body_weight(self) -> float:
        return self.model("m", 80.0) * self.model("g", 9.81)

    def terrain(self) -> dict:
        try:
            return dict(section(self.config, "plant")["terrain"])
        except (TypeError, KeyError):
            return {}

    def controller(self) -> dict:
        try:
            return dict(section(self.config, "controller"))
        except (TypeError, KeyError):
            return {}


def _config(provenance: dict) -> Optional[dict]:
    cfg = provenance.get("config") if isinstance(provenance, dict) else None
    if not isinstance(cfg, dict):
        return None
    for key in ("scenario", "document"):   # recorder: full scenario, else the file as parsed
        if isinstance(cfg.get(key), dict):
            return cfg[key]
    return cfg if section(cfg, "/**") or section(cfg, "plant") else None


def load_run(bag, namespace: Optional[str] = None) -> RunData:
    """Decode states, events, step summaries, commands and status of one simulation."""
    bag = open_bag(bag) if not isinstance(bag, Bag) else bag
    summary_topic = topic_of(bag, SUMMARY, namespace)
    state_topic = topic_of(bag, STATE, namespace)
    if namespace is None:
        found = summary_topic or state_topic
        if found is None:
            raise BagError(f"{bag.path} holds neither tslip_vp_msgs/msg/State nor StepSummary "
                           "messages: it is not a recording of a tslip_vp simulation.")
        namespace = _namespace(found)
    notes = []
    if bag.recovered:
        notes.append(bag.report)

    cols = {k: [] for k in ("t", "tick", "step", "phase") + STATE_FIELDS}
    for log_time, m in decoded(bag, state_topic):
        t = getattr(m, "time", None)   # exact; older State definitions have only the stamp
        cols["t"].append(float(t) if t is not None else log_time * 1e-9)
        cols["tick"].append(m.tick)
        cols["step"].append(m.step)
        cols["phase"].append(m.phase)
        for f in STATE_FIELDS:
            cols[f].append(getattr(m, f))
    states = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
    if len(states["t"]):
        order = np.argsort(states["t"], kind="stable")
        states = {k: v[order] for k, v in states.items()}
    else:
        notes.append("the bag has no State messages: no figures of the motion")

    events = []
    for _, m in decoded(bag, topic_of(bag, CONTACT, namespace)):
        s = m.state
        events.append(Event(int(m.type), int(m.reason), int(m.step), int(m.tick), float(m.time),
                            s.x, s.y, s.grf_x, s.grf_y, s.foot_x, s.foot_y))
    events.sort(key=lambda e: e.time)

    commands = {}
    for _, m in decoded(bag, topic_of(bag, TOUCHDOWN, namespace)):
        commands[int(m.step)] = {"theta_td": m.theta_td, "r_vp": m.r_vp, "theta_vp": m.theta_vp,
                                 "vp_frame": int(m.vp_frame), "tick": int(getattr(m, "tick", 0))}
    status = None
    for _, m in decoded(bag, topic_of(bag, STATUS, namespace)):
        status = {"status": m.status, "reason": m.reason, "final": bool(m.final),
                  "steps": int(m.steps), "sim_time": float(m.sim_time)}
    steps = step_results(bag, namespace) if summary_topic else []
    if not steps:
        notes.append("the bag has no StepSummary messages: no per-step table")
    g = states["ground_height"]
    if len(g) and np.isnan(g).all() and steps:
        # a plant without ground sensing publishes no ground: draw the one its step table has
        known = np.array([r.step for r in steps])
        heights = np.array([r.ground_height for r in steps])
        # a state of a step past the table (the last apex) keeps the last step's ground
        j = np.clip(np.searchsorted(known, states["step"], side="right") - 1, 0, len(known) - 1)
        states["ground_height"] = heights[j]
        notes.append("the plant published no ground height (sim.ground_sensing false): the "
                     "ground drawn is the one of its StepSummary messages")
    return RunData(bag, namespace, states, events, steps, commands, status,
                   _config(bag.provenance), notes)


def write_table(bag, csv_path, namespace: Optional[str] = None) -> List[StepResult]:
    """The per-step table of a bag as CSV (analysis.table.write_csv's columns)."""
    from .table import write_csv
    rows = step_results(bag, namespace)
    write_csv(rows, csv_path)
    return rows

