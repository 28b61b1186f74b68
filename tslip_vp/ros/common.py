"""What the plant and controller nodes share: parameters, signals, process life, logging."""
from __future__ import annotations

import os
import re
import signal
import sys
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional, Sequence

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterType

from .. import config as C
from ..core.params import ParameterError

# parameters rclpy declares itself
RCLPY_PARAMETERS = C.RCLPY_PARAMETERS
_ROS_TYPES = [(bool, ParameterType.PARAMETER_BOOL), (int, ParameterType.PARAMETER_INTEGER),
              (float, ParameterType.PARAMETER_DOUBLE), (str, ParameterType.PARAMETER_STRING)]
_ARRAY_TYPES = {ParameterType.PARAMETER_BOOL: ParameterType.PARAMETER_BOOL_ARRAY,
                ParameterType.PARAMETER_INTEGER: ParameterType.PARAMETER_INTEGER_ARRAY,
                ParameterType.PARAMETER_DOUBLE: ParameterType.PARAMETER_DOUBLE_ARRAY,
                ParameterType.PARAMETER_STRING: ParameterType.PARAMETER_STRING_ARRAY}


def shared_defaults() -> Dict[str, Any]:
    """Dotted defaults of the `/**` section (the model), from the default scenario."""
    return {k: v for k, v in C.node_defaults("plant").items() if k.startswith("model.")}


def plant_defaults() -> Dict[str, Any]:
    """The plant's physics parameters (n_steps, sim.*, terrain.*, initial.*) with
    the default scenario's values; a list without entries is None (declared unset)."""
    return {k: v for k, v in C.node_defaults("plant").items()
            if not k.startswith(("model.", "transport."))}


def controller_defaults() -> Dict[str, Any]:
    return {k: v for k, v in C.node_defaults("controller").items()
            if not k.startswith(("model.", "transport."))}


def ros_type(value) -> int:
    """The ParameterType of a default (what `ros2 param describe` shows as its type)."""
    if isinstance(value, (list, tuple)):
        inner = {ros_type(v) for v in value}
        return _ARRAY_TYPES.get(inner.pop(), ParameterType.PARAMETER_NOT_SET) \
            if len(inner) == 1 else ParameterType.PARAMETER_DOUBLE_ARRAY
    for t, rt in _ROS_TYPES:
        if isinstance(value, t):
            return rt
    return ParameterType.PARAMETER_NOT_SET


def descriptor(role: str, name: str, default) -> ParameterDescriptor:
    """This parameter's own descriptor: description with units, type, a range only where
    the core's valid set is a closed range, read_only only where a change could never take
    effect. Typing stays dynamic (the core accepts 80 for 80.0): the core validates."""
    d = ParameterDescriptor(description=C.describe(role, name), dynamic_typing=True,
                            read_only=C.read_only(role, name), type=ros_type(default))
    rng = C.closed_range(name)
    if rng is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(rng[0]),
                                                     to_value=float(rng[1]), step=0.0)]
    return d


def declare(node, defaults: Dict[str, Any], role: str):
    """Declare dotted parameters, each with its own descriptor. rclpy's own refusals (a
    value outside a range) become a ParameterError naming the parameter."""
    from rclpy.exceptions import ParameterException
    for name, value in defaults.items():
        try:
            node.declare_parameter(name, value, descriptor(role, name, value))
        except ParameterException as e:
            given = node._parameter_overrides.get(name)
            shown = f" = {given.value!r}" if given is not None else ""
            raise ParameterError(f"parameter '{name}'{shown} is refused: "
                                 f"{' '.join(str(e).split())}") from None


def declare_all(node, role: str, groups, rclpy_names=()) -> None:
    """Declare every group of dotted defaults; refuse overrides that name none of them."""
    known = set(rclpy_names)
    for g in groups:
        declare(node, g, role)
        known |= set(g)
    unknown = sorted(n for n in overridden_names(node)
                     if n not in known and not n.startswith(C.RCLPY_PREFIXES))
    if unknown:
        raise ParameterError(C.unknown_message(role, unknown))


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


def describe_error(e: Exception, group: str = "") -> str:
    """'invalid parameter: parameter 'model.c' = -1.0 must be >= 0'."""
    return f"invalid parameter: {e}"


# -- the command line of an executable (before rclpy: tslip_vp/ros/entry.py) ------------
def check_sections_apply(node, role: str, argv: Sequence[str]) -> None:
    """A parameter file with sections for this node's role of which none applies to this
    node (e.g. `plant:` given to /sim1/plant) is an error, not a silent default run."""
    from .entry import params_files, split_args
    _, ros = split_args(argv)
    ns = node.get_namespace()
    for f in params_files(ros):
        sections = C.parse_sections(C.read_yaml(f), f"parameter file {f!r}")
        own = [k for k, _ in sections if C._section_node(k) == role]
        if own and not any(C.section_matches(k, node.get_fully_qualified_name()) for k in own):
            raise ParameterError(f"parameter file {f!r}: section {own[0]!r} does not apply to "
                                 f"{node.get_fully_qualified_name()} (namespace {ns!r}): key it "
                                 f"'/**/{role}' to apply in any namespace")


def declare_table(node, table: Dict[str, tuple], defaults: Optional[Dict[str, Any]] = None):
    """Declare a node's parameters from a {name: (default, description)} table
    (tslip_vp/parameters.py), each with its own descriptor; returns {name: value}. A value of
    another type than its default's is a ParameterError naming it (an integer for a double
    is taken)."""
    from rclpy.exceptions import ParameterException
    out = {}
    for name, (default, text) in table.items():
        default = (defaults or {}).get(name, default)
        d = ParameterDescriptor(description=text, dynamic_typing=True, type=ros_type(default))
        try:
            v = node.declare_parameter(name, default, d).value
        except ParameterException as e:
            raise ParameterError(f"parameter '{name}' is refused: {' '.join(str(e).split())}") \
                from None
        if isinstance(v, (tuple, list)) or _is_array(v):
            v = list(v)
        if isinstance(default, float) and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        if default is not None and ros_type(v) != ros_type(default) \
                and not (isinstance(default, list) and v == []):
            raise ParameterError(f"parameter '{name}' = {v!r} must be of the type of its "
                                 f"default {default!r}")
        out[name] = v
    return out


def start_error(prog: str, e: Exception) -> int:
    """rclpy.init's RCLError (a parameter file rcl cannot parse, a bad remap) in one line."""
    msg = " ".join(str(e).split())
    msg = re.sub(r", at /\S+:\d+", "", msg)
    return fatal(f"{prog}: cannot start: {msg}")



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


def check_cpu_latency(t: Dict[str, Any]) -> None:
    """transport.cpu_latency_us is an integer (microseconds; < 0: no PM QoS request)."""
    v = t["transport.cpu_latency_us"]
    if isinstance(v, bool) or not isinstance(v, int) or v > 2**31 - 1:
        raise ParameterError(f"parameter 'transport.cpu_latency_us' = {v!r} must be an integer "
                             "number of microseconds (< 0: no PM QoS request)")


def check_cpu(t: Dict[str, Any]) -> None:
    """transport.cpu is an integer: < 0 none, else a CPU this process may run on."""
    v = t["transport.cpu"]
    if isinstance(v, bool) or not isinstance(v, int):
        raise ParameterError(f"parameter 'transport.cpu' = {v!r} must be an integer (a CPU "
                             "number; < 0: no pinning)")
    if v >= 0 and v not in os.sched_getaffinity(0):
        raise ParameterError(f"parameter 'transport.cpu' = {v} is not a CPU this process may "
                             f"run on ({', '.join(map(str, sorted(os.sched_getaffinity(0))))})")


def writer_gids(node, topic: str) -> set:
    """The gids of the writers of `topic` (a resolved name) in `node`'s graph: a peer has left
    when none of those it had at binding is there (the plant's controller, the controller's
    plant)."""
    return {bytes(i.endpoint_gid) for i in node.get_publishers_info_by_topic(topic)}


def graph_view(node, topic: str) -> str:
    """One line of what `node`'s graph holds now: the writers of `topic` (node and the
    gid's last bytes) and the nodes it knows (for a "left the graph" decision's log)."""
    writers = [f"{i.node_namespace.rstrip('/')}/{i.node_name}:{bytes(i.endpoint_gid)[-4:].hex()}"
               for i in node.get_publishers_info_by_topic(topic)]
    nodes = sorted(f"{ns.rstrip('/')}/{n}" for n, ns in node.get_node_names_and_namespaces())
    return f"the graph now: writers of {topic}: {writers or 'none'}; nodes: {nodes}"


def pin_to_cpu(cpu: int, logger=None) -> int:
    """Run every thread of this process on `cpu` from now on (transport.cpu; < 0: nothing):
    the threads there now (DDS's included, started with the participant) and, inherited,
    every thread they start later. Returns how many threads were pinned (said to `logger`).

    Why (CONTRACT.md, "Performance"): a lockstep tick is a strict ping-pong, and on the
    development machine (a VM) a wake-up of a thread on the other, idle vCPU costs both
    sides tens of microseconds; on one CPU the pair's CPU per tick was about half."""
    if cpu < 0:
        return 0
    n = 0
    for tid in os.listdir("/proc/self/task"):
        try:
            os.sched_setaffinity(int(tid), {cpu})
            n += 1
        except (ProcessLookupError, FileNotFoundError):
            pass                  # a thread that ended meanwhile
    if logger is not None:
        logger.info(f"transport.cpu: {n} threads run on CPU {cpu}")
    return n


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
    # a crash in native code (rcl, Fast DDS) leaves the Python traceback in the node's log;
    # `kill -USR1 PID` writes every thread's traceback there too (a node that seems hung)
    faulthandler.enable()
    faulthandler.register(signal.SIGUSR1, all_threads=True)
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
