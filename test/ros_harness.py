"""Shared by the test_ros_* tests: real node processes over real Fast DDS.

One private ROS_DOMAIN_ID per test run, held under an OS lock for the whole run
(tslip_vp.ros.launch.process_domain: concurrent test runs on one machine never share
one), discovery on localhost only, ROS logs in a temporary folder (removed at exit;
a killed run's is removed by the next); each test uses its own namespace on top. Nothing here sleeps and then asserts: waits are on matched
counts, messages and exit codes, each with a deadline.
"""
from __future__ import annotations

import atexit
import dataclasses
import math
import os
import signal
import time
from pathlib import Path
from typing import List, Optional

import numpy as np

from tslip_vp.ros.launch import OwnedTmpDir, process_domain

DOMAIN_ID = process_domain().domain_id
_LOG = OwnedTmpDir("tslip_vp_test_ros_log_")
atexit.register(_LOG.cleanup)
LOG_DIR = _LOG.name
os.environ["ROS_DOMAIN_ID"] = str(DOMAIN_ID)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["ROS_LOG_DIR"] = LOG_DIR

REPO = Path(__file__).resolve().parents[1]
DEFAULT = REPO / "config" / "default.yaml"


def unique_ns(name: str) -> str:
    """A namespace unique to this test run (two runs that share a domain id stay apart)."""
    return f"/{name.strip('/')}_{os.getpid()}"


def env() -> dict:
    return dict(os.environ)


def scenario(tmp_path, name: str, n_steps: int = 8, terrain=None, controller=None, sim=None,
             initial=None, **extra) -> Path:
    """A short scenario based on config/default.yaml, written to tmp_path."""
    from tslip_vp.config import load_scenario, write_scenario
    sc = load_scenario(DEFAULT)
    kw = {"n_steps": n_steps}
    if terrain:
        kw["terrain"] = dataclasses.replace(sc.terrain, **terrain)
    if controller:
        kw["controller"] = dataclasses.replace(sc.controller, **controller)
    if sim:
        kw["sim"] = dataclasses.replace(sc.sim, **sim)
    if initial:
        kw["initial"] = dataclasses.replace(sc.initial, **initial)
    sc = dataclasses.replace(sc, **kw)
    return write_scenario(sc, Path(tmp_path) / f"{name}.yaml", **extra)


LEVEL = {"kind": "level"}
STEP_DOWN = {"kind": "step_down", "step_height": -0.2, "i_sd": 3}


# -- the in-process reference -------------------------------------------------------
@dataclasses.dataclass
class Reference:
    states: List[tuple]        # state_floats the plant node publishes, ticks 0..K
    contacts: List[tuple]
    results: list
    summary: object
    command_ticks: List[int]   # tick 0 and the apex ticks: a touch-down command is applied there


def reference(path) -> Reference:
    """core.engine.Engine on the same scenario file, as the messages the plant publishes.

    The engine records each tick's state as the plant node publishes it (before the
    touch-down command answering it); this also builds the plant node's states with the
    core Plant and Controller tick by tick and checks that they equal the engine's in
    every float.
    """
    from tslip_vp.config import load_scenario
    from tslip_vp.core import layout as L
    from tslip_vp.core.engine import Controller, Engine, Plant
    from tslip_vp.ros.convert import (STATE_FLOATS, contact_floats, event_to_contact,
                                      obs_to_state, state_floats, bits)
    sc = load_scenario(path)
    rate = sc.sim.control_rate
    blocks, events = [], []
    eng = Engine(sc, on_event=events.append, on_ticks=blocks.append)
    results = eng.run()
    rows = np.concatenate(blocks) if blocks else np.zeros((0, L.N_O))
    engine_states = [state_floats(obs_to_state(rows[k], k, rate)) for k in range(len(rows))]
    contacts = [contact_floats(event_to_contact(ev, rate)) for ev in events]

    # the plant node's view of the same run
    plant = Plant.from_scenario(sc)
    ctrl = Controller(sc.controller, sc.model.d_hip, plant.observation(), sc.model.c)
    states, command_ticks, apex, steps = [], [], None, 0
    while True:
        obs = plant.observation()
        states.append(state_floats(obs_to_state(obs, plant.k, rate)))
        if plant.done or steps >= sc.n_steps:
            break
        if plant.awaiting_command:
            command_ticks.append(plant.k)
            plant.apply_command(ctrl.command if apex is None else ctrl.on_apex(apex))
        for ev in plant.tick(ctrl.hip_torque(obs)):
            if ev.type == L.EV_APEX:
                apex, steps = ev.apex, steps + 1
    assert len(states) == len(engine_states)
    for k, (a, b) in enumerate(zip(states, engine_states)):
        assert bits(a) == bits(b), f"tick {k}: the core Plant differs from the engine"
    return Reference(states, contacts, results, eng.summary, command_ticks)


# -- processes -------------------------------------------------------------------------
class Sim:
    """A plant and (optionally) a controller in a namespace, watched by a monitor node in this
    process that collects every state, contact event, step summary, status and refusal of
    the run. As bringup does, the run's identity (run_id) is given to both nodes and the
    monitor before they start (a controller_params "transport.run_id": 0 makes the
    controller bind to the first State of tick 0 instead)."""

    def __init__(self, tmp_path, scenario_path, namespace: str, controller: bool = True,
                 plant_params: Optional[dict] = None, controller_params: Optional[dict] = None,
                 exe=None, monitor: bool = True, streams: bool = True,
                 controller_env: Optional[dict] = None):
        from tslip_vp.ros.launch import executable, params_file_for, ros_args
        from tslip_vp.ros.topics import new_id
        self.tmp = Path(tmp_path)
        self.ns = unique_ns(namespace)
        self.exe = exe or executable
        self.run_id = (plant_params or {}).get("transport.run_id") or new_id()
        pp = {"transport.wait_for": ["state:2", "contact:2", "step_summary:1"],
              "transport.run_id": self.run_id}
        if not controller:
            pp["transport.wait_for"] = ["state:1", "contact:1"]
        if not monitor:
            pp["transport.wait_for"] = ["state:1", "contact:1"]
        pp.update(plant_params or {})
        cp = {"transport.run_id": self.run_id}
        cp.update(controller_params or {})
        self.params = params_file_for(scenario_path, self.tmp, self.ns, plant=pp, controller=cp)
        self.spin = None
        self.mon = None
        if monitor:
            from tslip_vp.ros.monitor import BackgroundSpin, EpisodeMonitor
            self.spin = BackgroundSpin(DOMAIN_ID)
            self.mon = self.spin.add(EpisodeMonitor("test_monitor", namespace=self.ns, streams=streams,
                                                    run_id=self.run_id,
                                                    context=self.spin.context))
            self.spin.start()
        self.plant = self._start("plant", ros_args(self.params, self.ns))
        self.controller = self._start("controller", ros_args(self.params, self.ns, clock_remap=True),
                                      controller_env) if controller else None

    def _start(self, name, args, extra_env=None):
        from tslip_vp.ros.launch import NodeProcess
        out = open(self.tmp / f"{self.ns.strip('/')}.{name}.out", "w")
        err = open(self.tmp / f"{self.ns.strip('/')}.{name}.err", "w")
        return NodeProcess(name, self.exe(name) + args, env=dict(env(), **(extra_env or {})),
                           stdout=out, stderr=err)

    def log(self, name: str) -> str:
        p = self.tmp / f"{self.ns.strip('/')}.{name}.err"
        o = self.tmp / f"{self.ns.strip('/')}.{name}.out"
        return (p.read_text() if p.exists() else "") + (o.read_text() if o.exists() else "")

    def wait_final(self, timeout: float = 120.0):
        assert self.mon.wait_for(lambda: self.mon.final is not None, timeout), \
            f"no final status in {timeout} s\n--- plant:\n{self.log('plant')}\n--- controller:\n" \
            f"{self.log('controller') if self.controller else ''}"
        return self.mon.final

    def wait_exit(self, proc, timeout: float = 30.0) -> int:
        rc = proc.wait(timeout)
        assert rc is not None, f"{proc.name} did not exit in {timeout} s\n" + self.where(proc)
        return rc

    def where(self, proc) -> str:
        """The log of a node that is still running, with every thread's traceback (the nodes
        dump them on SIGUSR1: ros/common.py init_rclpy) once the dump has stopped growing."""
        err = self.tmp / f"{self.ns.strip('/')}.{proc.name}.err"
        size = lambda: err.stat().st_size if err.exists() else 0
        before, last = size(), -1
        os.kill(proc.pid, signal.SIGUSR1)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and proc.poll() is None:
            now = size()
            if now == last and "most recent call first" in err.read_text()[before:]:
                break
            last = now
            proc.wait(0.1)
        return f"--- {proc.name} (log, then its threads):\n{err.read_text()[-8000:]}"

    def close(self):
        from tslip_vp.ros.launch import stop_all
        stop_all([p for p in (self.plant, self.controller) if p is not None], grace=5.0)
        if self.spin is not None:
            self.spin.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def collected(sim: Sim):
    """(states, contacts, results) received by the monitor, as comparable tuples."""
    from tslip_vp.ros.convert import contact_floats, state_floats, summary_to_result
    mon = sim.mon
    with mon.cond:
        states = [state_floats(m) for m in mon.states]
        contacts = [contact_floats(m) for m in mon.contacts]
        results = [summary_to_result(m) for m in mon.summaries]
    return states, contacts, results


def _missing_ticks(states, last: int) -> str:
    have = {m.tick for m in list(states)}
    gone = [k for k in range(last + 1) if k not in have]
    if not gone:
        return "(none missing)"
    runs, start = [], gone[0]
    for a, b in zip(gone, gone[1:] + [None]):
        if b != a + 1:
            runs.append(f"{start}..{a}" if a > start else f"{a}")
            if b is not None:
                start = b
    return f"(missing ticks {', '.join(runs[:10])}{' ...' if len(runs) > 10 else ''})"


def assert_bit_equal(sim: Sim, ref: Reference):
    """Every float of every State, ContactEvent and StepSummary equals the engine's, bit for bit."""
    from tslip_vp.ros.convert import bits
    final = sim.mon.final
    mon = sim.mon
    # the final status is published after the last state: all are in once the counts match
    # (contact events too: their reader is another one, taken in any order with the others')
    assert mon.wait_for(lambda: len(mon.states) >= final.ticks + 1
                        and len(mon.summaries) >= len(ref.results)
                        and len(mon.contacts) >= len(ref.contacts), 10.0), \
        (f"the monitor has {len(mon.states)} states of {final.ticks + 1} "
         f"{_missing_ticks(mon.states, final.ticks)}, {len(mon.summaries)} step summaries of "
         f"{len(ref.results)}, {len(mon.contacts)} contact events of {len(ref.contacts)} "
         f"({mon.foreign} of other runs); executor: {sim.spin.error or 'spinning'}")
    states, contacts, results = collected(sim)
    assert [s[0] for s in states] == list(range(len(states))), "states missing or out of order"
    assert len(states) == len(ref.states), (len(states), len(ref.states))
    for k, (a, b) in enumerate(zip(states, ref.states)):
        assert bits(a) == bits(b), f"state of tick {k} differs:\nDDS  {a}\ncore {b}"
    assert len(contacts) == len(ref.contacts), (len(contacts), len(ref.contacts))
    for a, b in zip(contacts, ref.contacts):
        assert bits(a) == bits(b), f"contact event differs:\nDDS  {a}\ncore {b}"
    assert len(results) == len(ref.results)
    for a, b in zip(results, ref.results):
        assert bits(dataclasses.astuple(a)) == bits(dataclasses.astuple(b)), \
            f"step summary {a.step} differs:\nDDS  {a}\ncore {b}"
    s = ref.summary
    assert (final.status, final.steps, final.ticks) == (s.status, s.steps, s.ticks)
    assert final.sim_time == s.sim_time


def children_of(pid: int) -> List[int]:
    """PIDs whose parent is pid (from /proc)."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            if int(fields[1]) == pid:
                out.append(int(d))
        except (OSError, IndexError, ValueError):
            pass
    return out


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rsplit(")", 1)[1].split()[0]
        return state != "Z"
    except OSError:
        return False
