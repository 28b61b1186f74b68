"""Scenario files: ROS 2 parameter YAML that the nodes load as they are.

Layout (one file per scenario under config/):

    /**:                         # read by every node: the robot model
      ros__parameters:
        model: {m: 80.0, J: 4.58, l0: 1.0, k: 20000.0, d_hip: 0.1, g: 9.81, c: 800.0}
    plant:
      ros__parameters:
        n_steps: 60
        sim: {mode: sampled, control_rate: 1000.0, ...}
        terrain: {kind: step_down, step_height: -0.2, i_sd: 10}
        initial: {x: 0.0, y: 1.1, x_dot: 5.0, theta: 1.5708, theta_dot: 0.0}
    controller:
      ros__parameters:
        vp_type: vp_b
        r_vp: -0.3
        ...                      # every ControllerParams field

Nested maps become dotted ROS parameter names ("model.c", "sim.mode").
Anything else a node needs (transport settings) lives in its own section and
is ignored here. Unknown keys in the sections above are refused by name.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any, Dict

import yaml

from .core.engine import Scenario
from .core.params import (ApexState, ControllerParams, ModelParams, ParameterError, SimParams,
                          from_mapping)
from .core.terrain import Terrain

PLANT_GROUPS = {"sim": SimParams, "terrain": Terrain, "initial": ApexState}
# node-only settings (transport, timeouts) that the physics ignores
TRANSPORT_KEYS = {"transport", "use_sim_time"}
CONFIG_DIR = Path(__file__).resolve().parent.parent / "config"


class ConfigError(ValueError):
    """A scenario file that cannot be used; the message says which file and why."""


def _section(doc: dict, name: str) -> dict:
    sec = doc.get(name) or {}
    params = sec.get("ros__parameters") if isinstance(sec, dict) else None
    return dict(params or {})


def scenario_from_sections(shared: dict, plant: dict, controller: dict) -> Scenario:
    """Build a Scenario from the three parameter sections (nested maps)."""
    model = from_mapping(ModelParams, dict(shared.get("model", {})), "model")
    groups = {}
    for key, cls in PLANT_GROUPS.items():
        data = dict(plant.get(key, {}) or {})
        if "heights" in data:
            data["heights"] = tuple(data["heights"])
        groups[key] = from_mapping(cls, data, key)
    unknown = sorted(set(plant) - set(PLANT_GROUPS) - {"n_steps"} - TRANSPORT_KEYS)
    if unknown:
        raise ParameterError(f"unknown plant parameter{'s' if len(unknown) > 1 else ''} "
                             f"{', '.join(repr(u) for u in unknown)}")
    ctrl = from_mapping(ControllerParams,
                        {k: v for k, v in controller.items() if k not in TRANSPORT_KEYS},
                        "controller")
    n_steps = plant.get("n_steps", Scenario.n_steps)
    return Scenario(model=model, controller=ctrl, n_steps=n_steps, **groups)


def load_scenario(path) -> Scenario:
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"scenario file {str(path)!r} does not exist")
    try:
        doc = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as e:
        raise ConfigError(f"scenario file {str(path)!r} is not valid YAML: {e}") from None
    if not isinstance(doc, dict):
        raise ConfigError(f"scenario file {str(path)!r} is not a map of node sections")
    try:
        return scenario_from_sections(_section(doc, "/**"), _section(doc, "plant"),
                                      _section(doc, "controller"))
    except (ParameterError, TypeError) as e:
        raise ConfigError(f"scenario file {str(path)!r}: {e}") from None


def scenario_to_doc(sc: Scenario, extra_plant: Dict[str, Any] = None,
                    extra_controller: Dict[str, Any] = None) -> dict:
    """The parameter-file document for a Scenario (inverse of load_scenario)."""
    def clean(d):
        out = {}
        for k, v in d.items():
            if isinstance(v, tuple):
                if not v:
                    continue          # ROS cannot type an empty list parameter
                v = [float(x) for x in v]
            out[k] = v
        return out
    plant = {"n_steps": sc.n_steps}
    for key in PLANT_GROUPS:
        group = clean(dataclasses.asdict(getattr(sc, key)))
        if group:                     # an all-default empty group is left out
            plant[key] = group
    plant.update(extra_plant or {})
    ctrl = clean(dataclasses.asdict(sc.controller))
    ctrl.update(extra_controller or {})
    return {"/**": {"ros__parameters": {"model": dataclasses.asdict(sc.model)}},
            "plant": {"ros__parameters": plant},
            "controller": {"ros__parameters": ctrl}}


def flatten(d: dict, prefix: str = "") -> Dict[str, Any]:
    """Nested maps to dotted ROS parameter names."""
    out = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, name + "."))
        else:
            out[name] = v
    return out


def unflatten(flat: Dict[str, Any]) -> dict:
    out: dict = {}
    for name, v in flat.items():
        cur = out
        parts = name.split(".")
        for p in parts[:-1]:
            cur = cur.setdefault(p, {})
        cur[parts[-1]] = v
    return out


def write_scenario(sc: Scenario, path, header: str = "", **extra) -> Path:
    path = Path(path)
    text = yaml.safe_dump(scenario_to_doc(sc, **extra), sort_keys=False)
    path.write_text((header.rstrip() + "\n" if header else "") + text)
    return path
