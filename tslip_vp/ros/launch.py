"""Which nodes a simulation runs, and starting and stopping their processes.

`simulation_nodes()` is the one description of a run's node graph (plain data:
executables, namespace, parameter files and overrides, remaps); the launch file
(launch/tslip_vp.launch.py, launch_ros Node actions) and bringup (processes) both
start what it returns. `launch`/`launch_ros` are not on PyPI, so bringup uses the
small part of them the product needs: find an executable the way `ros2 run` does,
build its `--ros-args`, run it in its own process group, stop it by its own PID, make
it die with its parent (common.die_with_parent), allocate a private ROS domain under an
OS lock and keep temporary folders that a killed run leaves behind from piling up.
Importing this module needs no ROS package.
"""
from __future__ import annotations

import fcntl
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple, Union

import yaml

PACKAGE = "tslip_vp"
MODULES = {"plant": "tslip_vp.ros.plant_node", "controller": "tslip_vp.ros.controller_node",
           "recorder": "tslip_vp.ros.recorder_node", "markers": "tslip_vp.ros.markers_node",
           "player": "tslip_vp.ros.player_node"}


# Who subscribes what, of the topics a node waits for subscribers on before it starts
# (the plant's transport.wait_for, the controller's transport.wait_for, the markers node's
# wait_for_subscribers): every data subscriber of the graph is matched before tick 0, so
# nothing of the episode is missed.
SUBSCRIBES = {
    "controller": ("clock", "state", "contact"),
    "recorder": ("clock", "state", "contact", "step_summary", "command_refusals",
                 "hip_torque", "touchdown", "markers"),
    "markers": ("state", "touchdown"),
    "plant": ("hip_torque", "touchdown"),
    "monitor": ("step_summary",),          # bringup's own table of the steps
}
PUBLISHES = {"plant": ("clock", "state", "contact", "step_summary", "command_refusals"),
             "controller": ("hip_torque", "touchdown"), "markers": ("markers",)}


@dataclass(frozen=True)
class NodeSpec:
    """One node of a simulation, as launch_ros's Node action takes it."""
    executable: str                        # also the node's name
    namespace: str                         # '' (root) or '/ns'
    parameters: Tuple[Union[str, dict], ...] = ()   # parameter files and {name: value}, in order
    remappings: Tuple[Tuple[str, str], ...] = ()

    @property
    def name(self) -> str:
        return self.executable

    @property
    def fqn(self) -> str:
        return f"{self.namespace}/{self.executable}"


def simulation_nodes(scenario, namespace: str = "", transport: Optional[str] = None,
                     record: Optional[str] = None, markers: bool = False,
                     plant: Optional[dict] = None, controller: Optional[dict] = None,
                     monitor: bool = False, run_id: int = 0,
                     cpu: Optional[int] = None) -> List[NodeSpec]:
    """The nodes of one simulation: [recorder] [markers] plant controller.

    scenario: the parameter file every node but the recorder reads (the recorder stores it);
    record: a bag path (recorder and markers run); markers: run the markers node anyway;
    plant / controller: parameter overrides (dotted names), applied after the file;
    run_id: the run's transport.run_id for every node (0: the plant draws one, the others
    follow the first State they see); cpu: the plant's and the controller's transport.cpu
    (both on that CPU; None or < 0: unpinned);
    monitor: the starting process subscribes step_summary itself (bringup).
    Each node's wait counts follow from who else is in the list (SUBSCRIBES)."""
    ns = normalize_namespace(namespace)
    scenario = str(scenario)
    names = (["recorder"] if record else []) + (["markers"] if record or markers else []) \
        + ["plant", "controller"] + (["monitor"] if monitor else [])

    def wait_for(node: str) -> List[str]:
        counts = {t: sum(t in SUBSCRIBES.get(n, ()) for n in names if n != node)
                  for t in PUBLISHES[node]}
        return [t if n == 1 else f"{t}:{n}" for t, n in counts.items() if n > 0]

    ids = {"transport.run_id": int(run_id)} if run_id else {}
    nodes = []
    if record:
        rp = {"output": str(record), "config_file": scenario}
        rp.update(ids)
        nodes.append(NodeSpec("recorder", ns, (rp,)))
    if "markers" in names:
        wait = sum("markers" in SUBSCRIBES.get(n, ()) for n in names)
        nodes.append(NodeSpec("markers", ns, (scenario, {"wait_for_subscribers": wait, **ids})))
    pp = {"transport.wait_for": wait_for("plant"), **ids}
    if record:
        pp["transport.expect_recorder"] = True     # its flow control (RECORDING.md)
    if transport:
        pp["transport.mode"] = transport
    pin = {"transport.cpu": int(cpu)} if cpu is not None and int(cpu) >= 0 else {}
    pp.update(pin)
    pp.update(plant or {})
    nodes.append(NodeSpec("plant", ns, (scenario, pp)))
    cp = {"transport.wait_for": wait_for("controller"), **ids, **pin}
    cp.update(controller or {})
    # use_sim_time follows /clock: in a namespace, this simulation's own clock
    nodes.append(NodeSpec("controller", ns, (scenario, cp),
                          (("/clock", f"{ns}/clock"),) if ns else ()))
    return nodes


def node_command(spec: NodeSpec, out_dir) -> List[str]:
    """The command line that starts `spec` as launch_ros would: parameter dicts become a
    file keyed by the node's full name (applied after the files before it)."""
    files = []
    for j, p in enumerate(spec.parameters):
        if isinstance(p, dict):
            path = Path(out_dir) / (f"{spec.fqn.strip('/').replace('/', '_')}.{j}."
                                    f"{os.getpid()}.yaml")
            path.write_text(yaml.safe_dump({spec.fqn: {"ros__parameters": dict(p)}},
                                           sort_keys=False))
            files.append(path)
        else:
            files.append(p)
    return executable(spec.executable) + ros_args(
        namespace=spec.namespace, remaps=[f"{a}:={b}" for a, b in spec.remappings],
        params_files=files)


def executable(name: str) -> List[str]:
    """`ros2 run tslip_vp NAME`: <prefix>/lib/tslip_vp/NAME from the ament index, else
    `python -m` the node's module."""
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_prefix
        try:
            path = Path(get_package_prefix(PACKAGE)) / "lib" / PACKAGE / name
            if path.is_file() and os.access(path, os.X_OK):
                return [str(path)]
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    return [sys.executable, "-m", MODULES[name]]


def normalize_namespace(ns: Optional[str]) -> str:
    """'' (root) or '/a/b'."""
    ns = (ns or "").strip()
    if ns in ("", "/"):
        return ""
    return "/" + ns.strip("/")


def params_file_for(scenario, out_dir, namespace: str = "", plant: Optional[dict] = None,
                    controller: Optional[dict] = None) -> Path:
    """One parameter file: the scenario file's sections as rcl reads them, then the
    overrides (dotted names, e.g. n_steps, transport.mode) in sections keyed by the
    nodes' full names, last, so they win over every section of the file."""
    from ..config import read_yaml
    scenario = Path(scenario)
    out = dict(read_yaml(scenario) or {})
    from ..config import unflatten
    ns = normalize_namespace(namespace)
    for key, extra in (("plant", plant), ("controller", controller)):
        if extra:   # a new last section; into the node's own section if the file has one
            sec = out.setdefault(f"{ns}/{key}", {}).setdefault("ros__parameters", {})
            _merge(sec, unflatten(dict(extra)))
    tag = ns.strip("/").replace("/", "_") or "root"
    path = Path(out_dir) / f"{scenario.stem}.{tag}.{os.getpid()}.yaml"
    path.write_text(yaml.safe_dump(out, sort_keys=False))
    return path


def _merge(into: dict, extra: dict):
    for k, v in extra.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            _merge(into[k], v)
        else:
            into[k] = v


def ros_args(params_file=None, namespace: str = "", params: Optional[Dict[str, object]] = None,
             remaps: Sequence[str] = (), clock_remap: bool = False,
             params_files: Sequence = ()) -> List[str]:
    """--ros-args for a node. clock_remap: /clock -> <namespace>/clock (a controller with
    use_sim_time in a namespace follows its own simulation's clock)."""
    ns = normalize_namespace(namespace)
    args = ["--ros-args"]
    if ns:
        args += ["-r", f"__ns:={ns}"]
        if clock_remap:
            args += ["-r", f"/clock:={ns}/clock"]
    for r in remaps:
        args += ["-r", r]
    for f in ([params_file] if params_file is not None else []) + list(params_files):
        args += ["--params-file", str(f)]
    for k, v in (params or {}).items():
        args += ["-p", f"{k}:={_yaml_value(v)}"]
    return args


def _yaml_value(v) -> str:
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(_yaml_value(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):             # quoted: rcl reads 'state:2' or '1e3' as a string
        return "'" + v.replace("'", "''") + "'"
    return str(v)


class NodeProcess:
    """One node in its own process group (so a terminal's Ctrl-C reaches only the parent,
    which then stops its children in order)."""

    def __init__(self, name: str, cmd: List[str], env=None, stdout=None, stderr=None, cwd=None,
                 pass_fds: Sequence[int] = ()):
        from .common import PARENT_ENV
        self.name, self.cmd = name, cmd
        env = dict(os.environ if env is None else env)
        # the child dies with this process however it dies (common.die_with_parent)
        env[PARENT_ENV] = str(os.getpid())
        self.popen = subprocess.Popen(cmd, env=env, stdout=stdout, stderr=stderr, cwd=cwd,
                                      start_new_session=True, pass_fds=tuple(pass_fds))
        self.pid = self.popen.pid

    def poll(self) -> Optional[int]:
        return self.popen.poll()

    @property
    def returncode(self) -> Optional[int]:
        return self.popen.returncode

    def send_signal(self, sig=signal.SIGTERM):
        if self.popen.poll() is None:
            try:
                os.killpg(self.pid, sig)       # the group this process leads (its own children too)
            except ProcessLookupError:
                pass

    def wait(self, timeout=None) -> Optional[int]:
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, grace: float = 5.0, sig=signal.SIGINT) -> int:
        """sig, then SIGTERM, each after `grace` seconds, then a traceback dump (SIGUSR1) and
        SIGKILL."""
        for s in (sig, signal.SIGTERM):
            if self.popen.poll() is not None:
                break
            self.send_signal(s)
            if self.wait(grace) is not None:
                break
        if self.popen.poll() is None:
            # where it hangs, into its log before it is killed: a node dumps its threads'
            # tracebacks on SIGUSR1 once it has started rclpy (common.init_rclpy; faulthandler
            # works inside C code); one that does not catch it yet would die of it
            if _catches(self.pid, signal.SIGUSR1):
                self.send_signal(signal.SIGUSR1)
                self.wait(0.5)
            if self.popen.poll() is None:
                self.send_signal(signal.SIGKILL)
                self.popen.wait()
        return self.popen.returncode


def _catches(pid: int, sig: int) -> bool:
    """Process `pid` has a handler for `sig` (SigCgt of /proc/PID/status)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("SigCgt:"):
                    return bool(int(line.split()[1], 16) >> (sig - 1) & 1)
    except OSError:
        pass
    return False


def stop_all(procs: Iterable[NodeProcess], grace: float = 5.0, sig=signal.SIGINT):
    """Signal every running process at once, then wait; escalate for the stubborn."""
    procs = [p for p in procs if p is not None]
    for p in procs:
        p.send_signal(sig)
    deadline = time.monotonic() + grace
    for p in procs:
        p.wait(max(0.0, deadline - time.monotonic()))
    for p in procs:
        if p.poll() is None:
            p.stop(grace=1.0, sig=signal.SIGTERM)


# -- the compiled kernel -------------------------------------------------------------------
def compile_kernel() -> float:
    """Compile (or load from numba's cache) what the nodes and the engine run, in this
    process, through their own warm-ups; returns the seconds it took. numba caches beside
    the sources until they change; a node that compiles at its start took 222 s at load 12
    (3-4 s from the cache), while its parameter services were already in the graph and its
    peers' timeouts ran (a controller gives up after 30 s without a State). ./setup and the
    tests (conftest.py) call it before any node starts."""
    import types
    t0 = time.monotonic()
    from ..config import default_scenario_path, load_scenario
    from ..core.batch import warm_up
    from .controller_node import ControllerNode
    from .plant_node import PlantNode
    sc = load_scenario(default_scenario_path())
    PlantNode._warm_up(types.SimpleNamespace(scenario=sc))
    ControllerNode._warm_up(types.SimpleNamespace(cp=sc.controller, d_hip=sc.model.d_hip,
                                                  c_model=sc.model.c))
    warm_up()
    return time.monotonic() - t0


# -- private domains ---------------------------------------------------------------------
# 1..101: 0 is everyone's default; above 101 Fast DDS's ports (7400 + 250 * id + ...) run into
# Linux's ephemeral port range (32768-60999).
DOMAIN_RANGE = (1, 101)
DOMAIN_LOCK_DIR_ENV = "TSLIP_VP_DOMAIN_LOCK_DIR"


class NoFreeDomain(RuntimeError):
    pass


class DomainLease:
    """A ROS_DOMAIN_ID held under an exclusive flock(2) on <lock dir>/<id>.lock.

    The lock belongs to the open file: it is released when every process holding the
    descriptor has closed it or died, however it died (no stale locks after kill -9).
    Pass `fd` to the children (NodeProcess(pass_fds=...)) and the domain stays taken
    until the last of them has exited, not just the process that allocated it."""

    def __init__(self, domain_id: int, fd: int, path: Path):
        self.domain_id, self.fd, self.path = domain_id, fd, path

    def release(self):
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1


def domain_lock_dir() -> Path:
    d = os.environ.get(DOMAIN_LOCK_DIR_ENV)
    return Path(d) if d else Path(tempfile.gettempdir()) / "tslip_vp_domains"


def _shared_dir(path: Path) -> Path:
    """A folder every user of the machine may create lock files in (sticky, like /tmp)."""
    try:
        path.mkdir(parents=True)
        os.chmod(path, 0o1777)
    except FileExistsError:
        pass
    return path


def try_lock(path: Path) -> Optional[int]:
    """An fd holding an exclusive flock on path, or None if another process holds it."""
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
    except PermissionError:                       # another user's lock file
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        return None
    return fd


def allocate_domain(first: int = DOMAIN_RANGE[0], last: int = DOMAIN_RANGE[1],
                    lock_dir: Optional[Path] = None) -> DomainLease:
    """Take a free private ROS_DOMAIN_ID in first..last (raises NoFreeDomain).

    The search starts at an id derived from the PID, so concurrent allocations
    mostly try different ids first; the lock, not the PID, makes them distinct."""
    d = _shared_dir(Path(lock_dir) if lock_dir else domain_lock_dir())
    ids = list(range(first, last + 1))
    start = os.getpid() % len(ids)
    for i in ids[start:] + ids[:start]:
        path = d / f"{i}.lock"
        fd = try_lock(path)
        if fd is None:
            continue
        try:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError:
            pass
        return DomainLease(i, fd, path)
    raise NoFreeDomain(f"no free private ROS domain: every id in {first}..{last} is held by "
                       f"another run (locks in {d}); set ROS_DOMAIN_ID (or --domain-id) to "
                       "choose one")


_PROCESS_DOMAIN: Optional[DomainLease] = None


def process_domain() -> DomainLease:
    """One private domain for this whole process, held until it exits (the test harnesses)."""
    global _PROCESS_DOMAIN
    if _PROCESS_DOMAIN is None:
        _PROCESS_DOMAIN = allocate_domain()
    return _PROCESS_DOMAIN


# -- temporary folders ---------------------------------------------------------------------
OWNER_LOCK = ".owner.lock"
UNLOCKED_MAX_AGE = 3600.0       # [s] a folder without an owner lock (older versions) is stale after this


class OwnedTmpDir:
    """A temporary folder whose owner holds a flock on a file inside it while it lives.

    Creating one first removes the stale folders of the same prefix: those whose owner
    lock is free (the owner died without cleaning up, e.g. by kill -9)."""

    def __init__(self, prefix: str, base: Optional[Path] = None):
        base = Path(base or tempfile.gettempdir())
        clean_stale_tmpdirs(prefix, base)
        # made under a hidden name, locked, then renamed: a cleaner never sees it unlocked
        hidden = Path(tempfile.mkdtemp(prefix=f".{prefix}{os.getpid()}_", dir=base))
        self._fd = try_lock(hidden / OWNER_LOCK)
        self.path = base / hidden.name[1:]
        os.rename(hidden, self.path)
        self.name = str(self.path)

    def cleanup(self):
        shutil.rmtree(self.path, ignore_errors=True)
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def clean_stale_tmpdirs(prefix: str, base: Optional[Path] = None) -> List[Path]:
    """Remove the folders base/<prefix>* that no living process owns; returns them."""
    base = Path(base or tempfile.gettempdir())
    removed = []
    for d in base.glob(f"{prefix}*"):
        try:
            st = d.stat()
            if not d.is_dir() or st.st_uid != os.getuid():
                continue
            lock = d / OWNER_LOCK
            if lock.exists():
                fd = try_lock(lock)
                if fd is None:
                    continue                          # its owner lives
                os.close(fd)
            elif time.time() - st.st_mtime < UNLOCKED_MAX_AGE:
                continue                              # an older version's, maybe still running
        except OSError:
            continue
        shutil.rmtree(d, ignore_errors=True)
        removed.append(d)
    return removed
