"""The node executables (setup.py's console_scripts, `ros2 run tslip_vp NAME`).

-h / --help and the checks of the command line happen here, before any ROS library is
loaded: help never starts DDS, and a missing, binary or malformed --params-file, or a
stray argument, is one line and exit 2 instead of an rcl error. Then the node's main().
"""
from __future__ import annotations

import ast
import importlib
import importlib.util
import sys
from typing import Callable, Dict, List, Optional, Sequence

from .launch import MODULES

TOPICS = {
    "plant": """topics (relative: a namespace puts the simulation under it):
  publishes   clock (rosgraph_msgs/Clock), state, contact, step_summary, episode_status
              (latched), command_refusals (tslip_vp_msgs/...)
  subscribes  hip_torque, touchdown (tslip_vp_msgs/HipTorqueCommand, TouchdownCommand)
exit status: 0 completed, 1 fall or damping limit, 2 error""",
    "controller": """topics (relative: a namespace puts the simulation under it; in a namespace
start it with -r /clock:=/NS/clock so use_sim_time follows its own plant):
  subscribes  state, contact, episode_status (tslip_vp_msgs/...), /clock
  publishes   hip_torque, touchdown (tslip_vp_msgs/HipTorqueCommand, TouchdownCommand)
exit status: 0 after the plant's final status (or Ctrl-C), 2 error""",
    "recorder": """topics: subscribes the contract topics of its namespace (and, with discover,
every other topic under it); writes an MCAP bag in rosbag2's layout
exit status: 0 bag closed, 2 error""",
    "player": """topics: publishes every topic of the bag (remap moves them), /clock with
publish_clock
exit status: 0 played, 2 error""",
    "markers": """topics: subscribes state, touchdown; publishes markers
(visualization_msgs/MarkerArray, frame 'world')
exit status: 0, 2 error""",
}


def split_args(argv: Sequence[str]):
    """(the executable's own arguments, the ROS arguments) of sys.argv-style argv."""
    own, ros, in_ros = [], [], False
    for a in list(argv)[1:]:
        if a == "--ros-args":
            in_ros = True
        elif a == "--" and in_ros:
            in_ros = False
        else:
            (ros if in_ros else own).append(a)
    return own, ros


def params_files(ros: Sequence[str]) -> List[str]:
    return [ros[i + 1] for i, a in enumerate(ros) if a == "--params-file" and i + 1 < len(ros)]


def parameters_of(name: str) -> Dict[str, tuple]:
    """{parameter: (default, description)} of a node executable."""
    from .. import config as C
    from .. import parameters as P
    if name in C.ROLES:
        values = C.node_defaults(name)
        if name == "controller":
            values["use_sim_time"] = True
        return {n: (v, C.describe(name, n)) for n, v in values.items()}
    table = dict(P.OTHER_NODES[name])
    if name == "recorder":
        from .recorder_node import KNOWN_TYPES
        table["topics"] = (list(KNOWN_TYPES), table["topics"][1])
    return table


def _summary(module: str) -> str:
    """The first paragraph of a module's docstring, read without importing it."""
    spec = importlib.util.find_spec(module)
    try:
        with open(spec.origin) as f:
            doc = ast.get_docstring(ast.parse(f.read())) or ""
    except (OSError, AttributeError, SyntaxError):
        doc = ""
    return doc.strip().split("\n\n")[0]


def help_text(name: str) -> str:
    """Usage of a node executable: what it does, its parameters with defaults and units,
    its topics and exit status."""
    from .. import config as C
    params = parameters_of(name)
    lines = [f"usage: ros2 run tslip_vp {name} [-h] [--ros-args [-r __ns:=/NS] "
             "[--params-file FILE] [-p NAME:=VALUE] ...]", "", _summary(MODULES[name]), "",
             "parameters (NAME = default, then what it is [units]):"]
    width = min(max((len(n) for n in params), default=10), 28)
    for n, (v, text) in params.items():
        lines.append(f"  {n:<{width}} = {'unset' if v is None else repr(v)}")
        lines.append(f"      {text}")
    if name in C.ROLES:
        lines += ["", f"Defaults: the default scenario ({C.default_scenario_path()}). A scenario "
                  f"file sets them in its sections '/**/{name}' and '/**' (the model); a "
                  "-p NAME:=VALUE after --params-file overrides the file (README, "
                  "\"Parameters\")."]
    lines += ["", TOPICS[name]]
    return "\n".join(lines) + "\n"


def check_command_line(argv: Sequence[str], name: str,
                       help_fn: Optional[Callable[[], str]] = None) -> Optional[int]:
    """Handle -h/--help and refuse stray arguments, before any DDS: an exit code, or None
    to go on. Every --params-file must exist and be a parameter file of this package's
    kind (config.parse_sections: known sections, values rcl can read)."""
    from .. import config as C
    own, ros = split_args(argv)
    if any(a in ("-h", "--help") for a in own):
        sys.stdout.write((help_fn or (lambda: help_text(name)))())
        sys.stdout.flush()
        return 0
    if own:
        return _fatal(f"{name}: unknown argument {own[0]!r} (try {name} --help; ROS arguments "
                      "go after --ros-args)")
    for i, a in enumerate(ros):
        if a in ("-p", "--param", "-r", "--remap") and (i + 1 >= len(ros) or ":=" not in ros[i + 1]):
            given = repr(ros[i + 1]) if i + 1 < len(ros) else "nothing"
            return _fatal(f"{name}: {a} {given}: expected NAME:=VALUE (try {name} --help)")
    for f in params_files(ros):
        try:
            C.parse_sections(C.read_yaml(f), f"parameter file {f!r}")
        except C.ConfigError as e:
            return _fatal(f"{name}: {e}")
    return None


def _fatal(msg: str) -> int:
    print(msg, file=sys.stderr, flush=True)
    return 2


def run(name: str, argv: Optional[Sequence[str]] = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    code = check_command_line(argv, name)
    if code is not None:
        return code
    return importlib.import_module(MODULES[name]).main(argv)


def plant() -> int:
    return run("plant")


def controller() -> int:
    return run("controller")


def recorder() -> int:
    return run("recorder")


def player() -> int:
    return run("player")


def markers() -> int:
    return run("markers")
