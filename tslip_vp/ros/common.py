"""What the plant and controller nodes share: parameters, signals, process life, logging."""
from __future__ import annotations

import os
import re
import signal
import sys
from pathlib import Path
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
    flat.setdefault("terrain.heights", None)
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



# -- transport.* values both nodes check (ParameterError names the parameter) ----------------
def check_seconds(t: Dict[str, Any], names: Iterable[str]) -> None:
    """Each named value is a finite number > 0 (a timeout, a period)."""
    for n in names:
        v = t[n]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < float("inf"):
            raise ParameterError(f"parameter '{n}' = {v!r} must be a finite number > 0")


def check_run_id(t: Dict[str, Any], zero: str) -> None:
    """transport.run_id is an integer >= 0; `zero` says what 0 means for this node."""
    rid = t["transport.run_id"]
    if isinstance(rid, bool) or not isinstance(rid, int) or rid < 0:
        raise ParameterError(f"parameter 'transport.run_id' = {rid!r} must be an integer >= 0 "
                             f"(0: {zero})")


def check_flag(t: Dict[str, Any], name: str) -> None:
    if not isinstance(t[name], bool):
        raise ParameterError(f"parameter '{name}' = {t[name]!r} must be true or false")


class StopFlag:
    """SIGINT/SIGTERM set a flag the node's loop polls (rclpy's own handlers are off, so the
    node can still publish its final status before it shuts down)."""

    def __init__(self):
        self.signum = 0
        for s in (signal.SIGINT, signal.SIGTERM):
            signal.signal(s, self._handler)

    def _handler(self, signum, frame):
        if not self.signum:
            self.signum = signum

    def __bool__(self):
        return self.signum != 0

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name if self.signum else ""

    def describe(self) -> str:
        """'SIGTERM', or what sent it when the parent's death did (die_with_parent)."""
        parent = parent_pid()
        if self.signum == PARENT_DEATH_SIGNAL and parent and not _alive(parent):
            return f"{self.name} (the parent process {parent} died)"
        return self.name


# -- dying with the parent -------------------------------------------------------------------
# NodeProcess (ros/launch.py) puts its own PID here for the child
PARENT_ENV = "TSLIP_VP_PARENT_PID"
PARENT_DEATH_SIGNAL = signal.SIGTERM
PR_SET_PDEATHSIG = 1


def parent_pid() -> int:
    try:
        return int(os.environ.get(PARENT_ENV, "0"))
    except ValueError:
        return 0


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def die_with_parent():
    """A process started by NodeProcess gets SIGTERM when its parent dies, however it dies
    (kill -9 included): Linux's parent-death signal, prctl(PR_SET_PDEATHSIG). The
    StopFlag turns that into an orderly end (final status, then exit).

    The signal comes when the thread that started the child ends: NodeProcess is used
    from the parent's main thread. A parent that died before this call is caught by the
    check that follows it (the child has been re-parented)."""
    parent = parent_pid()
    if not parent:
        return
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, int(PARENT_DEATH_SIGNAL), 0, 0, 0)
    except (OSError, AttributeError):
        return                                    # not Linux: no parent-death signal
    if os.getppid() != parent and not _alive(parent):
        os.kill(os.getpid(), PARENT_DEATH_SIGNAL)


# -- DDS settings of the node suite ----------------------------------------------------------
DDS_PROFILE = Path(__file__).resolve().parent / "fastdds_profile.xml"
PROFILE_ENVS = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def use_dds_profile():
    """Fast DDS settings of the suite's processes (fastdds_profile.xml: a 2 s participant
    lease, so a killed peer leaves the graph in about 2 s instead of 20 s, and a 100 ms
    writer heartbeat, so a lost sample is repaired and acknowledged in about 0.1 s instead
    of 3 s), unless the user chose a profiles file."""
    if not any(os.environ.get(e) for e in PROFILE_ENVS) and DDS_PROFILE.is_file():
        os.environ[PROFILE_ENVS[0]] = str(DDS_PROFILE)


def init_rclpy(args=None):
    import faulthandler
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    # a crash in native code (rcl, Fast DDS) leaves the Python traceback in the node's log
    faulthandler.enable()
    die_with_parent()
    use_dds_profile()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)


def shutdown_rclpy():
    import rclpy
    try:
        if rclpy.ok():
            rclpy.shutdown()
    except Exception:
        pass


def exit_now(code: int):
    """End the process with `code` once the node is shut down, without the interpreter's
    teardown: with a DDS reader of a dead peer still matched that takes about 0.6 s more,
    and every node is to exit within 2 s of the end of its episode (CONTRACT.md)."""
    import logging
    try:
        import rclpy
        rclpy.get_default_context().destroy()
    except Exception:
        pass
    logging.shutdown()
    for f in (sys.stdout, sys.stderr):
        try:
            f.flush()
        except Exception:
            pass
    os._exit(code if isinstance(code, int) else 2)


def fatal(msg: str, code: int = 2) -> int:
    print(msg, file=sys.stderr, flush=True)
    return code
