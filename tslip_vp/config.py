"""Scenario files: ROS 2 parameter YAML that the nodes load as they are.

Layout (one file per scenario under config/):

    /**/plant:                   # the plant node, in any namespace
      ros__parameters:
        n_steps: 60
        sim: {mode: sampled, control_rate: 1000.0, ...}
        terrain: {kind: step_down, step_height: -0.2, i_sd: 3}
        initial: {x: 0.0, y: 1.1, x_dot: 5.0, theta: 1.5708, theta_dot: 0.0}
    /**/controller:              # the controller node, in any namespace
      ros__parameters:
        vp_type: vp_b
        r_vp: -0.3
        ...                      # ControllerParams fields
    /**:                         # every node: the robot model
      ros__parameters:
        model: {m: 80.0, J: 4.58, l0: 1.0, k: 20000.0, d_hip: 0.1, g: 9.81, c: 800.0}

Nested maps become dotted ROS parameter names ("model.c", "sim.mode").

The rule, the same for `run`, `simulate`, `tune`, the report and the nodes:
- A file is an overlay on the default scenario (config/default.yaml, which is itself
  an overlay on the core's defaults): what it does not set keeps its default value.
  The nodes' declared defaults are the default scenario, so a node started with no
  parameter file runs the default episode.
- Sections are matched to nodes as rcl matches them (`/**` every node, `/**/plant` the
  plant in any namespace, `plant` or `/plant` only the plant at the root, `/sim1/plant`
  only in /sim1); where several set a parameter, the one that comes later in the file
  wins. A section names a node of this package (plant, controller, recorder, markers,
  player), `/**`, or is `tuning` (provenance, no node reads it); anything else is refused.
- An unknown parameter is refused by name; an empty file, a file that sets nothing for
  the plant or the controller, and a section for the plant or controller that does not
  apply in the namespace of the run are refused.
- Values are read as rcl reads them (libyaml, then: y/yes/on/true.. are booleans,
  what C's strtoll reads whole is an integer, what strtod reads whole is a double
  (1e3, .5, .inf), everything else a string; a quoted value is a string). A list
  must hold one type. `null` is the string 'null'; for a list parameter (terrain.heights,
  the controller's *_offset) it means "no entries", as `ros2 param dump` writes an
  unset one.
Every problem is a ConfigError with one line naming the file, the section and the
parameter.
"""
from __future__ import annotations

import dataclasses
import difflib
import functools
import re
import sys
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import yaml

# libyaml's parser when PyYAML has it: the same documents, ~7x faster (sweeps load files by
# the hundred)
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

from .core.engine import Scenario
from .core.params import (ApexState, ControllerParams, ModelParams, ParameterError,
                          SimParams)
from .core.terrain import Terrain
from . import parameters as P
from .rclyaml import ConfigError, loads, positive_int, rcl_scalar, read_yaml  # noqa: F401

PLANT_GROUPS = {"sim": SimParams, "terrain": Terrain, "initial": ApexState}
ROLES = ("plant", "controller")
# nodes of this package that may have a section in a scenario file
NODES = ("plant", "controller", "recorder", "markers", "player")
PROVENANCE_SECTIONS = ("tuning",)
# parameters rclpy declares itself, and its QoS overrides
RCLPY_PARAMETERS = {"use_sim_time", "start_type_description_service"}
RCLPY_PREFIXES = ("qos_overrides.",)
TRANSPORT = {"plant": P.PLANT_TRANSPORT, "controller": P.CONTROLLER_TRANSPORT}
NULL_WORDS = ("null", "~", "")
CONFIG_DIR = Path(__file__).resolve().parent.parent / "config"
SECTIONS = {"/**": "model (every node)", "/**/plant": "the plant node",
            "/**/controller": "the controller node"}


# -- sections and how rcl matches them to nodes ---------------------------------------------
_TOKEN = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*|\*|\*\*)$")


def _tokens(key: str) -> Optional[List[str]]:
    toks = key.strip("/").split("/") if key.strip("/") else []
    if not toks or not all(_TOKEN.match(t) for t in toks):
        return None
    return toks


def section_matches(key: str, fqn: str) -> bool:
    """Whether parameter-file section `key` applies to the node `fqn` ('/ns/name'), as rcl
    matches: a key without a leading '/' is taken from the root, `*` is one name, `**` any."""
    toks = _tokens(key)
    if toks is None:
        return False
    pattern = "".join({"*": "/[^/]+", "**": "(?:/[^/]+)*"}.get(t, "/" + re.escape(t))
                      for t in toks)
    return re.fullmatch(pattern, "/" + fqn.strip("/")) is not None


def node_fqn(namespace: str, name: str) -> str:
    ns = "/" + (namespace or "").strip("/")
    return ns.rstrip("/") + "/" + name


def _section_node(key: str) -> Optional[str]:
    """'*' for a section of every node, the node's name, or None (not a node section)."""
    toks = _tokens(key)
    if toks is None:
        return None
    return "*" if toks[-1] in ("*", "**") else toks[-1]


def parse_sections(doc, where: str) -> List[Tuple[str, Dict[str, Any]]]:
    """[(section key, flat parameters)] of a parameter-file document, in file order.

    Refuses what neither rcl nor this package would use: a document that is not a map of
    sections, a section without `ros__parameters`, an unknown or misspelled section, a
    list mixing types, an empty map."""
    if doc is None or doc == {}:
        raise ConfigError(f"{where} is empty: a scenario file sets parameters in sections "
                          f"{', '.join(repr(s) for s in SECTIONS)}")
    if not isinstance(doc, dict):
        raise ConfigError(f"{where} is not a map of node sections ({', '.join(SECTIONS)})")
    out = []
    for key, body in doc.items():
        if not isinstance(key, str):
            raise ConfigError(f"{where}: section {key!r} is not a node name")
        node = _section_node(key)
        if key in PROVENANCE_SECTIONS:
            continue
        if node is None or (node != "*" and node not in NODES):
            raise ConfigError(f"{where}: unknown section {key!r}{_suggest(key, _section_forms())}"
                              f"; the sections are {', '.join(repr(s) for s in SECTIONS)} "
                              f"(and {', '.join(n for n in NODES if n not in ROLES)}, "
                              f"{', '.join(PROVENANCE_SECTIONS)})")
        if not isinstance(body, dict) or set(body) != {"ros__parameters"}:
            found = sorted(body) if isinstance(body, dict) else body
            raise ConfigError(f"{where}: section {key!r} must hold exactly 'ros__parameters:' "
                              f"(a map of parameters), not {found!r}")
        params = body["ros__parameters"]
        if not isinstance(params, dict) or not params:
            raise ConfigError(f"{where}: section {key!r}: 'ros__parameters' must be a non-empty "
                              f"map of parameters, not {params!r}")
        flat = flatten(params)
        for name, value in flat.items():
            _check_rcl_value(value, f"{where}: section {key!r}: parameter {name!r}")
        out.append((key, flat))
    return out


def _section_forms():
    return list(SECTIONS) + list(NODES) + [f"/**/{n}" for n in NODES] + list(PROVENANCE_SECTIONS)


def _check_rcl_value(value, where: str):
    """What rcl's parameter-file parser accepts: a scalar or a list of scalars of one type."""
    if isinstance(value, dict):
        raise ConfigError(f"{where}: an empty map is not a value")
    if isinstance(value, list):
        if any(isinstance(v, (list, dict)) for v in value):
            raise ConfigError(f"{where} = {value!r}: a list of lists or maps is not a "
                              "parameter value")
        kinds = {type(v) for v in value}
        if len(kinds) > 1:
            hint = " (write 1000.0, not 1000, in a list of doubles)" \
                if kinds == {int, float} else ""
            raise ConfigError(f"{where} = {value!r} mixes "
                              f"{' and '.join(sorted(_kind(k) for k in kinds))}: rcl refuses "
                              f"a list of more than one type{hint}")


def _kind(t) -> str:
    return {bool: "booleans", int: "integers", float: "doubles", str: "strings"}.get(t, t.__name__)


def _suggest(name: str, choices) -> str:
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def role_overrides(sections, where: str, namespace: str = "") -> Dict[str, Dict[str, tuple]]:
    """{role: {name: (value, section key)}}: what the file sets for the plant and the
    controller in `namespace`, merged in file order as rcl merges it (later wins)."""
    out: Dict[str, Dict[str, tuple]] = {r: {} for r in ROLES}
    for role in ROLES:
        fqn = node_fqn(namespace, role)
        own = [k for k, _ in sections if _section_node(k) == role]
        if own and not any(section_matches(k, fqn) for k in own):
            raise ConfigError(f"{where}: section {own[0]!r} does not apply to {fqn} (namespace "
                              f"{'/' + namespace.strip('/')!r}): key it '/**/{role}' to apply "
                              "in any namespace")
        for key, flat in sections:
            if section_matches(key, fqn):
                for name, value in flat.items():
                    out[role][name] = (value, key)
    return out


# -- the nodes' parameters --------------------------------------------------------------------
def _list_fields(cls) -> set:
    return {f.name for f in dataclasses.fields(cls) if isinstance(f.default, tuple)}


def _is_rclpy(name: str) -> bool:
    return name in RCLPY_PARAMETERS or name.startswith(RCLPY_PREFIXES)


def scenario_parameters(sc: Scenario) -> Dict[str, Dict[str, Any]]:
    """{role: {dotted name: value}} of a Scenario (physics only). A list without entries is
    None: a node declares it unset (rclpy would type an empty list a byte array)."""
    doc = scenario_to_doc(sc)
    model = flatten(doc["/**"]["ros__parameters"])
    out = {}
    for role, groups in (("plant", PLANT_GROUPS), ("controller", {})):
        flat = dict(model)
        flat.update(flatten(doc[f"/**/{role}"]["ros__parameters"]))
        out[role] = flat
    lists = {"plant": [f"{g}.{n}" for g, cls in PLANT_GROUPS.items() for n in _list_fields(cls)],
             "controller": sorted(_list_fields(ControllerParams))}
    for role, names in lists.items():
        for name in names:
            if not out[role].get(name):
                out[role][name] = None
    return out


def node_defaults(role: str) -> Dict[str, Any]:
    """The declared defaults of a node: the default scenario and the transport settings."""
    out = dict(_default_parameters()[role])
    out.update(TRANSPORT[role])
    return out


def describe(role: str, name: str) -> str:
    """The description of a node's parameter, with its units."""
    return (P.ROLE_DESCRIPTIONS.get((role, name)) or P.DESCRIPTIONS.get(name)
            or _source_comment(role, name) or name)


def closed_range(name: str) -> Optional[Tuple[float, float]]:
    return P.RANGES.get(name)


def read_only(role: str, name: str) -> bool:
    return (role, name) in P.READ_ONLY


def _source_comment(role: str, name: str) -> str:
    """The comment after a core field in params.py / terrain.py (fields without an entry in
    tslip_vp/parameters.py)."""
    import inspect
    group, _, field = name.rpartition(".")
    cls = {"model": ModelParams, **PLANT_GROUPS}.get(group) if group else (
        ControllerParams if role == "controller" else None)
    if cls is None:
        return ""
    try:
        src = inspect.getsource(cls)
    except (OSError, TypeError):
        return ""
    m = re.search(rf"^\s+{re.escape(field)}\s*:[^#\n]*#\s*(.+)$", src, re.M)
    return m.group(1).strip() if m else ""


@functools.lru_cache(maxsize=2)
def known_names(role: str) -> frozenset:
    """Every parameter name a node declares (the core's fields and its transport.*)."""
    return frozenset(scenario_parameters(Scenario())[role]) | frozenset(TRANSPORT[role])


def unknown_names(role: str, names) -> List[str]:
    known = known_names(role)
    return sorted(n for n in names if n not in known and not _is_rclpy(n))


def unknown_message(role: str, names, where: str = "") -> str:
    """'unknown plant parameter 'modle.k' (did you mean 'model.k'?)' for a list of names."""
    known = known_names(role)
    parts = []
    for n in names:
        group = sorted(k for k in known if k.startswith(n + "."))
        if group:
            parts.append(f"{n!r} (a group of parameters: {', '.join(group[:4])}"
                         f"{', ...' if len(group) > 4 else ''}; not a value)")
        else:
            other = [r for r in ROLES if r != role and n in known_names(r)]
            hint = f" (a {other[0]} parameter: set it in the {other[0]}'s section)" if other \
                else _suggest(n, known)
            parts.append(f"{n!r}{hint}")
    return (f"{where}unknown {role} parameter{'s' if len(parts) > 1 else ''} "
            f"{', '.join(parts)}")


def _coerce_list(name: str, value):
    """A list parameter's value as a tuple, None for 'no entries' (unset, [], null)."""
    if value is None or (isinstance(value, str) and value in NULL_WORDS):
        return None
    if isinstance(value, (list, tuple)) or type(value).__name__ == "array":
        value = list(value)
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return tuple(value)
    raise ParameterError(f"parameter '{name}' = {value!r} must be a list of numbers")


def _dotted(msg: str, group: str) -> str:
    """The core's "parameter 'c' ..." as "parameter 'model.c' ..."."""
    def sub(m):
        n = m.group(1)
        return m.group(0) if "." in n else f"parameter '{group}.{n}'"
    return re.sub(r"parameter '([^']+)'", sub, msg, count=1)


def _build(cls, group: str, data: Dict[str, Any]):
    lists = _list_fields(cls)
    kw = {}
    for k, v in data.items():
        name = f"{group}.{k}" if group else k
        if k in lists:
            v = _coerce_list(name, v)
            if v is None:
                continue
        kw[k] = v
    try:
        return cls(**kw)
    except ParameterError as e:
        raise ParameterError(_dotted(str(e), group) if group else str(e)) from None
    except (TypeError, ValueError) as e:      # a value the core could not even read
        raise ParameterError(f"invalid parameter in {group or 'the controller'!r}: {e}") from None


def scenario_from_parameters(plant: Optional[Dict[str, Any]] = None,
                             controller: Optional[Dict[str, Any]] = None) -> Scenario:
    """A Scenario from the dotted parameter values of the plant and/or the controller
    (transport and rclpy's parameters are ignored; what is missing is the core default).
    ParameterError names the dotted parameter."""
    base = Scenario()
    plant, controller = dict(plant or {}), dict(controller or {})
    for role, values in (("plant", plant), ("controller", controller)):
        bad = [n for n in unknown_names(role, values)]
        if bad:
            raise ParameterError(unknown_message(role, bad))
    model_of = {r: {k[6:]: v for k, v in vals.items() if k.startswith("model.")}
                for r, vals in (("plant", plant), ("controller", controller))}
    if plant and controller:
        for k in sorted(set(model_of["plant"]) | set(model_of["controller"])):
            a, b = model_of["plant"].get(k), model_of["controller"].get(k)
            if a != b:
                raise ParameterError(f"parameter 'model.{k}' is {a!r} for the plant but {b!r} "
                                     "for the controller: set it once, in the '/**' section")
    model = _build(ModelParams, "model", model_of["plant"] if plant else model_of["controller"])
    groups = {}
    for group, cls in PLANT_GROUPS.items():
        data = {k[len(group) + 1:]: v for k, v in plant.items() if k.startswith(group + ".")}
        groups[group] = _build(cls, group, data) if data else getattr(base, group)
    ctrl_data = {k: v for k, v in controller.items()
                 if not k.startswith(("model.", "transport.")) and not _is_rclpy(k)}
    ctrl = _build(ControllerParams, "", ctrl_data) if ctrl_data else base.controller
    n_steps = plant.get("n_steps", base.n_steps)
    try:
        return Scenario(model=model, controller=ctrl, n_steps=n_steps, **groups)
    except ParameterError as e:
        raise ParameterError(str(e)) from None


def scenario_from_sections(shared: dict, plant: dict, controller: dict) -> Scenario:
    """A Scenario from the nested maps of the `/**`, plant and controller sections."""
    shared = flatten(shared or {})
    p = {**shared, **flatten(plant or {})} if plant or shared else {}
    c = {**shared, **flatten(controller or {})} if controller else {}
    if p and c:
        return scenario_from_parameters(p, c)
    return scenario_from_parameters(p or None, c or None) if (p or c) else Scenario()


# -- the default scenario and loading a file over it ----------------------------------------
def default_scenario_path() -> Path:
    """config/default.yaml of the source tree, else the installed share/tslip_vp/config."""
    if (CONFIG_DIR / "default.yaml").is_file():
        return CONFIG_DIR / "default.yaml"
    candidates = []
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(Path(get_package_share_directory("tslip_vp")))
    except Exception:
        pass
    candidates.append(Path(sys.prefix) / "share" / "tslip_vp")
    for share in candidates:
        if (share / "config" / "default.yaml").is_file():
            return share / "config" / "default.yaml"
    return CONFIG_DIR / "default.yaml"


@functools.lru_cache(maxsize=1)
def _default_parameters() -> Dict[str, Dict[str, Any]]:
    return scenario_parameters(default_scenario())


@functools.lru_cache(maxsize=1)
def default_scenario() -> Scenario:
    """The default scenario: config/default.yaml over the core's defaults."""
    return _load(default_scenario_path(), "", scenario_parameters(Scenario()))


def load_scenario(path, namespace: str = "") -> Scenario:
    """A scenario file as an overlay on the default scenario, read as the plant and the
    controller in `namespace` read it. ConfigError names the file, section and parameter."""
    return _load(path, namespace, _default_parameters())


def _load(path, namespace, base) -> Scenario:
    where = repr(str(path))
    sections = parse_sections(read_yaml(path), where)
    over = role_overrides(sections, where, namespace)
    if not over["plant"] and not over["controller"]:
        keys = [k for k in read_yaml(path)]
        raise ConfigError(f"{where} sets no parameter of the plant or the controller "
                          f"(its sections: {', '.join(repr(k) for k in keys)})")
    values = {}
    for role in ROLES:
        bad = unknown_names(role, over[role])
        if bad:
            sec = over[role][bad[0]][1]
            raise ConfigError(unknown_message(role, bad, f"{where}: section {sec!r}: "))
        values[role] = dict(base[role])
        values[role].update({n: v for n, (v, _) in over[role].items()})
    try:
        return scenario_from_parameters(values["plant"], values["controller"])
    except ParameterError as e:
        m = re.search(r"parameter '([^'\[]+)", str(e))
        name = m.group(1) if m else ""
        sec = next((over[r][name][1] for r in ROLES if name in over[r]), None)
        raise ConfigError(f"{where}: {'section ' + repr(sec) + ': ' if sec else ''}{e}") from None


def section(doc: dict, role: str) -> dict:
    """The ros__parameters of the section a scenario document has for `role` ('/**',
    'plant', 'controller'), whichever way it is keyed; {} if none."""
    keys = ["/**"] if role == "/**" else [f"/**/{role}", role, f"/{role}"]
    for k in keys:
        sec = (doc or {}).get(k)
        if isinstance(sec, dict) and isinstance(sec.get("ros__parameters"), dict):
            return sec["ros__parameters"]
    return {}


# -- writing ---------------------------------------------------------------------------------
def scenario_to_doc(sc: Scenario, extra_plant: Dict[str, Any] = None,
                    extra_controller: Dict[str, Any] = None) -> dict:
    """The parameter-file document for a Scenario (inverse of load_scenario).

    The node sections come first and `/**` last: rcl merges sections in the order they
    first appear, and a `-p name:=value` given after --params-file goes into the `/**`
    section, so with this order it overrides any value of the file."""
    def clean(d):
        out = {}
        for k, v in d.items():
            if isinstance(v, tuple):
                # [] (rcl: unset) is "no entries", written out so the file does not inherit
                # the default scenario's list
                v = [float(x) for x in v]
            out[k] = v
        return out
    plant = {"n_steps": sc.n_steps}
    for key in PLANT_GROUPS:
        group = clean(dataclasses.asdict(getattr(sc, key)))
        if group:                     # an all-default empty group is left out
            plant[key] = group
    plant.update(unflatten(extra_plant or {}))
    ctrl = clean(dataclasses.asdict(sc.controller))
    ctrl.update(unflatten(extra_controller or {}))
    return {"/**/plant": {"ros__parameters": plant},
            "/**/controller": {"ros__parameters": ctrl},
            "/**": {"ros__parameters": {"model": dataclasses.asdict(sc.model)}}}


def flatten(d: dict, prefix: str = "") -> Dict[str, Any]:
    """Nested maps to dotted ROS parameter names."""
    out = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict) and v:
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
