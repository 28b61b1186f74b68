"""Starting and stopping the node processes (bringup, tests, benchmark).

`launch`/`launch_ros` are not on PyPI, so this is the small part of them the
product needs: find an executable the way `ros2 run` does, build its
`--ros-args`, run it in its own process group, stop it by its own PID.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence

import yaml

PACKAGE = "tslip_vp"
MODULES = {"plant": "tslip_vp.ros.plant_node", "controller": "tslip_vp.ros.controller_node",
           "recorder": "tslip_vp.ros.recorder_node", "markers": "tslip_vp.ros.markers_node",
           "player": "tslip_vp.ros.player_node", "bringup": "tslip_vp.bringup"}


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
    """The scenario file rewritten as the parameter file the nodes are started with.

    Sections keyed `plant:` / `controller:` only match the nodes /plant and
    /controller; keyed `/**/plant:` they match in any namespace. Overrides
    (dotted names, e.g. n_steps, transport.mode) go into the section itself: a
    `-p name:=value` on the command line applies to every node (`/**`), and rclpy
    lets a node's own section win over `/**`, so it would not override the file.
    """
    from ..config import unflatten
    scenario = Path(scenario)
    doc = yaml.safe_load(scenario.read_text()) or {}
    out = {}
    for key, sec in doc.items():
        out[f"/**/{key}" if key in ("plant", "controller") else key] = sec
    for key, extra in (("plant", plant), ("controller", controller)):
        if not extra:
            continue
        sec = out.setdefault(f"/**/{key}", {}).setdefault("ros__parameters", {})
        _merge(sec, unflatten(dict(extra)))
    out = _prune(out)
    tag = normalize_namespace(namespace).strip("/").replace("/", "_") or "root"
    path = Path(out_dir) / f"{scenario.stem}.{tag}.{os.getpid()}.yaml"
    path.write_text(yaml.safe_dump(out, sort_keys=False))
    return path


def _prune(d):
    """Drop empty maps: rcl's parameter-file parser refuses `key: {}`."""
    if not isinstance(d, dict):
        return d
    out = {}
    for k, v in d.items():
        v = _prune(v)
        if isinstance(v, dict) and not v:
            continue
        out[k] = v
    return out


def _merge(into: dict, extra: dict):
    for k, v in extra.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            _merge(into[k], v)
        else:
            into[k] = v


def ros_args(params_file=None, namespace: str = "", params: Optional[Dict[str, object]] = None,
             remaps: Sequence[str] = (), clock_remap: bool = False) -> List[str]:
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
    if params_file is not None:
        args += ["--params-file", str(params_file)]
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
    return str(v)


class NodeProcess:
    """One node in its own process group (so a terminal's Ctrl-C reaches only the parent,
    which then stops its children in order)."""

    def __init__(self, name: str, cmd: List[str], env=None, stdout=None, stderr=None, cwd=None):
        self.name, self.cmd = name, cmd
        self.popen = subprocess.Popen(cmd, env=dict(os.environ if env is None else env),
                                      stdout=stdout, stderr=stderr, cwd=cwd,
                                      start_new_session=True)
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
        """sig, then SIGTERM, then SIGKILL, each after `grace` seconds."""
        for s in (sig, signal.SIGTERM):
            if self.popen.poll() is not None:
                break
            self.send_signal(s)
            if self.wait(grace) is not None:
                break
        if self.popen.poll() is None:
            self.send_signal(signal.SIGKILL)
            self.popen.wait()
        return self.popen.returncode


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


def private_domain_id(seed: Optional[int] = None) -> int:
    """A ROS_DOMAIN_ID in 1..101 derived from a pid (0 is everyone's default)."""
    return 1 + (os.getpid() if seed is None else seed) % 101
