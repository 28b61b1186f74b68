"""What the plant and controller nodes share: parameters, executor, signals, logging."""
from __future__ import annotations

import re
import signal
import sys
from typing import Any, Dict, Iterable, Optional

from rcl_interfaces.msg import ParameterDescriptor

from ..config import flatten, scenario_to_doc
from ..core.engine import Scenario
from ..core.params import ModelParams, ParameterError, from_mapping

DYNAMIC = ParameterDescriptor(dynamic_typing=True)
# parameters rclpy declares itself
RCLPY_PARAMETERS = {"use_sim_time", "start_type_description_service"}


def shared_defaults() -> Dict[str, Any]:
    """Dotted defaults of the `/**` section (the model)."""
    return flatten(scenario_to_doc(Scenario())["/**"]["ros__parameters"])


def plant_defaults() -> Dict[str, Any]:
    flat = flatten(scenario_to_doc(Scenario())["plant"]["ros__parameters"])
    # empty tuples: no typed ROS default
    for name in ("terrain.heights", "damping.steps", "damping.values"):
        flat.setdefault(name, None)
    return flat


def controller_defaults() -> Dict[str, Any]:
    return flatten(scenario_to_doc(Scenario())["controller"]["ros__parameters"])


def declare(node, defaults: Dict[str, Any], descriptor: ParameterDescriptor = DYNAMIC):
    """Declare dotted parameters (dynamic typing: the core validates the values)."""
    for name, value in defaults.items():
        node.declare_parameter(name, value, descriptor)


def declare_all(node, role: str, groups, rclpy_names=()) -> None:
    """Declare every group of dotted defaults; refuse overrides that name none of them."""
    known = set(rclpy_names)
    for g in groups:
        declare(node, g)
        known |= set(g)
    unknown = sorted(n for n in overridden_names(node)
                     if n not in known and not n.startswith("qos_overrides."))
    if unknown:
        raise ParameterError(f"unknown {role} parameter{'s' if len(unknown) > 1 else ''} "
                             f"{', '.join(repr(u) for u in unknown)}")


def overridden_names(node) -> Iterable[str]:
    """Names given on the command line / in parameter files (rclpy keeps them on the node)."""
    return list(getattr(node, "_parameter_overrides", {}).keys())


def param_values(node, names: Iterable[str], changes: Optional[Dict[str, Any]] = None):
    """{name: value} for declared names, with pending changes applied; unset ones left out."""
    out = {}
    for n in names:
        v = changes[n] if changes and n in changes else node.get_parameter(n).value
        if v is not None:
            out[n] = list(v) if isinstance(v, (tuple, list)) or _is_array(v) else v
    return out


def _is_array(v) -> bool:
    return type(v).__name__ == "array"


def locate_parameter_error(shared: dict, section: dict, groups: Dict[str, type]) -> str:
    """The group ('model', 'sim', 'terrain', 'initial') behind a ParameterError, or ''.

    The core's messages name the field ('c'); validating group by group tells
    which group it belongs to, so the node can name the dotted parameter.
    """
    try:
        from_mapping(ModelParams, dict(shared.get("model", {})), "model")
    except (ParameterError, TypeError):
        return "model"
    for key, cls in groups.items():
        data = dict(section.get(key, {}) or {})
        for key_list in ("heights", "steps", "values"):
            if data.get(key_list) is not None:
                data[key_list] = tuple(data[key_list])
        try:
            from_mapping(cls, data, key)
        except (ParameterError, TypeError):
            return key
    return ""


def describe_error(e: Exception, group: str) -> str:
    """'model.c: parameter 'c' = -1.0 must be >= 0' style message."""
    msg = str(e)
    if group:
        m = re.search(r"parameter '([^']+)'", msg)
        if m and "." not in m.group(1):
            return f"invalid parameter '{group}.{m.group(1)}': {msg}"
        return f"invalid parameter in '{group}': {msg}"
    return f"invalid parameter: {msg}"


def make_executor(kind: str):
    """'events' (rclpy's EventsExecutor: about 1.6x the round trips) or 'single'."""
    if kind == "events":
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    if kind == "single":
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor()
    raise ParameterError(f"parameter 'transport.executor' = {kind!r} is not one of ['events', 'single']")


class StopFlag:
    """SIGINT/SIGTERM set a flag the node's loop polls (rclpy's own handlers are off, so the
    node can still publish its final status before it shuts down)."""

    def __init__(self):
        self.signum = 0
        for s in (signal.SIGINT, signal.SIGTERM):
            signal.signal(s, self._handler)

    def _handler(self, signum, frame):
        self.signum = signum

    def __bool__(self):
        return self.signum != 0

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name if self.signum else ""


def init_rclpy(args=None):
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)


def shutdown_rclpy():
    import rclpy
    try:
        if rclpy.ok():
            rclpy.shutdown()
    except Exception:
        pass


def fatal(msg: str, code: int = 2) -> int:
    print(msg, file=sys.stderr, flush=True)
    return code
