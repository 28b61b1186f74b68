"""ROS-native use of the installed package: parameters that describe themselves (read
through the parameter services, as `ros2 param describe` does), `ros2 param dump` output
that loads back into the same run, --help without DDS, starts with no arguments and in a
namespace with the installed parameter file, the node list the launch file and bringup
share, package.xml against the imports, and the README's colcon workspace command."""
from __future__ import annotations

import ast
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import types
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from ros_harness import DOMAIN_ID, Sim, env, reference, unique_ns

REPO = Path(__file__).resolve().parents[1]
EXECUTABLES = ["plant", "controller", "recorder", "player", "markers", "bringup"]


def _lib():
    from ament_index_python.packages import get_package_prefix
    return Path(get_package_prefix("tslip_vp")) / "lib" / "tslip_vp"


def _share():
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory("tslip_vp"))


# -- the node list --------------------------------------------------------------------------
def test_node_list_waits_for_every_subscriber_it_starts(tmp_path):
    from tslip_vp.ros.launch import simulation_nodes
    plain = simulation_nodes("s.yaml")
    assert [n.name for n in plain] == ["plant", "controller"]
    plant, ctrl = plain
    assert plant.namespace == "" and ctrl.remappings == ()          # root: /clock is ours
    assert plant.parameters == ("s.yaml", {"transport.wait_for": ["clock", "state", "contact"]})
    assert ctrl.parameters == ("s.yaml", {"transport.wait_for": ["hip_torque", "touchdown"]})
    rec = simulation_nodes("s.yaml", "sim2/", transport="realtime", record="runs/b",
                           plant={"n_steps": 9}, monitor=True, run_id=7)
    names = [n.name for n in rec]
    assert names == ["recorder", "markers", "plant", "controller"]
    by = {n.name: n for n in rec}
    assert all(n.namespace == "/sim2" for n in rec)
    assert by["recorder"].parameters == ({"output": "runs/b", "config_file": "s.yaml",
                                          "transport.run_id": 7},)
    assert by["markers"].parameters == ("s.yaml", {"wait_for_subscribers": 1,
                                                   "transport.run_id": 7})
    # the plant's topics: controller + recorder + markers + bringup's table, as counted
    assert by["plant"].parameters[1] == {
        "transport.wait_for": ["clock:2", "state:3", "contact:2", "step_summary:2",
                               "command_refusals"],
        "transport.run_id": 7,
        "transport.expect_recorder": True,     # the recorder's flow control (RECORDING.md)
        "transport.mode": "realtime", "n_steps": 9}
    assert by["controller"].parameters[1] == {"transport.wait_for": ["hip_torque:2",
                                                                     "touchdown:3"],
                                              "transport.run_id": 7}
    assert by["controller"].remappings == (("/clock", "/sim2/clock"),)
    assert [n.name for n in simulation_nodes("s.yaml", markers=True)] == \
        ["markers", "plant", "controller"]
    # --cpu / cpu:= pins both nodes to one CPU; < 0 (the launch file's default) none
    pinned = simulation_nodes("s.yaml", cpu=1, plant={"n_steps": 2})
    assert [n.parameters[1]["transport.cpu"] for n in pinned] == [1, 1]
    assert all("transport.cpu" not in n.parameters[1]
               for cpu in (None, -1) for n in simulation_nodes("s.yaml", cpu=cpu))


def test_node_command_gives_the_overrides_the_last_word(tmp_path):
    """bringup starts a NodeSpec as launch_ros would: the dict becomes a file keyed by the
    node's full name after the scenario file; rcl then lets it win over the file."""
    from test_ros_convert import rcl_overrides
    from tslip_vp.ros.launch import node_command, simulation_nodes
    plant = simulation_nodes(REPO / "config" / "default.yaml", "/sim3",
                             plant={"n_steps": 4})[0]
    cmd = node_command(plant, tmp_path)
    ros = cmd[cmd.index("--ros-args") + 1:]
    assert ros[:2] == ["-r", "__ns:=/sim3"]
    got = rcl_overrides(ros, "plant")
    assert got["n_steps"] == 4 and got["model.k"] == 20000.0 and got["sim.h_max"] == 0.001
    assert got["transport.wait_for"] == ["clock", "state", "contact"]


STUBBORN = ("import faulthandler, signal, sys, time\n"
            "for s in (signal.SIGINT, signal.SIGTERM): signal.signal(s, signal.SIG_IGN)\n"
            "if sys.argv[1] == 'dump': faulthandler.register(signal.SIGUSR1, all_threads=True)\n"
            "print('ready', flush=True)\n"
            "def hung_in_teardown(): time.sleep(120)\n"
            "hung_in_teardown()\n")


@pytest.mark.parametrize("dumps", [True, False])
def test_a_node_that_ignores_sigint_and_sigterm_dumps_its_tracebacks_then_is_killed(tmp_path,
                                                                                     dumps):
    """NodeProcess.stop escalates to SIGKILL; before it, a process that catches SIGUSR1 (a
    node, common.init_rclpy) writes where it hangs into its log. One that does not catch it
    is not sent it (it would die of SIGUSR1, not be killed)."""
    from tslip_vp.ros.launch import NodeProcess
    log = tmp_path / "node.log"
    with open(log, "w") as f:
        p = NodeProcess("stubborn", [sys.executable, "-c", STUBBORN, "dump" if dumps else "-"],
                        stdout=f, stderr=f)
        deadline = time.monotonic() + 60
        while "ready" not in log.read_text():
            assert p.poll() is None and time.monotonic() < deadline, log.read_text()
            p.wait(0.05)
        assert p.stop(grace=0.2) == -signal.SIGKILL
    text = log.read_text()
    assert ("hung_in_teardown" in text) == dumps, text


def test_launch_file_is_installed_and_starts_the_node_list(monkeypatch):
    """CI has no `launch` (not on PyPI): the launch file is run against stand-ins of the
    four launch/launch_ros names it uses, which record what it asks for."""
    src = _share() / "launch" / "tslip_vp.launch.py"
    assert src.is_file(), "launch/tslip_vp.launch.py is not installed to share/tslip_vp/launch"
    made = {}

    class Node:
        def __init__(self, **kw):
            made.setdefault("nodes", []).append(kw)

    class LaunchConfiguration:
        def __init__(self, name):
            self.name = name

        def perform(self, context):
            return context[self.name]

    class Declare:
        def __init__(self, name, default_value, description):
            self.name, self.default, self.description = name, default_value, description

    class Opaque:
        def __init__(self, function):
            self.function = function

    fake = {"launch": types.SimpleNamespace(LaunchDescription=list),
            "launch.actions": types.SimpleNamespace(DeclareLaunchArgument=Declare,
                                                    OpaqueFunction=Opaque),
            "launch.substitutions": types.SimpleNamespace(LaunchConfiguration=LaunchConfiguration),
            "launch_ros": types.SimpleNamespace(), "launch_ros.actions":
                types.SimpleNamespace(Node=Node)}
    for k, v in fake.items():
        monkeypatch.setitem(sys.modules, k, v)
    ns = {}
    exec(compile(src.read_text(), str(src), "exec"), ns)
    desc = ns["generate_launch_description"]()
    args = {a.name: a.default for a in desc if isinstance(a, Declare)}
    assert set(args) == {"scenario", "namespace", "transport", "record", "markers", "cpu"}
    assert Path(args["scenario"]).name == "default.yaml" and Path(args["scenario"]).is_file()
    opaque = [a for a in desc if isinstance(a, Opaque)][0]
    context = dict(args, namespace="sim2", record="/tmp/bag", cpu="1")
    opaque.function(context)
    from tslip_vp.ros.common import PARENT_ENV
    from tslip_vp.ros.launch import simulation_nodes
    specs = simulation_nodes(args["scenario"], "sim2", transport="lockstep", record="/tmp/bag",
                             cpu=1)
    # each node dies with the launch process (this one here), however it dies
    assert made["nodes"] == [dict(package="tslip_vp", executable=s.executable, name=s.name,
                                  namespace="/sim2", parameters=list(s.parameters),
                                  remappings=list(s.remappings), output="screen",
                                  additional_env={PARENT_ENV: str(os.getpid())})
                             for s in specs]


# -- --help ----------------------------------------------------------------------------------
@pytest.mark.parametrize("exe", EXECUTABLES)
def test_help_prints_usage_and_exits_0_without_ros(tmp_path, exe):
    """With an RMW that does not exist, loading rcl at all exits 102, and rclpy.init would
    write a log file: --help does neither."""
    logs = tmp_path / "logs"
    logs.mkdir()
    e = dict(env(), RMW_IMPLEMENTATION="rmw_no_such_cpp", ROS_LOG_DIR=str(logs))
    for flag in ("--help", "-h"):
        p = subprocess.run([str(_lib() / exe), flag], capture_output=True, text=True,
                           timeout=60, env=e)
        assert p.returncode == 0, f"{exe} {flag}: {p.returncode}\n{p.stderr}"
        assert p.stdout.startswith("usage:") and "Traceback" not in p.stderr
        assert not list(logs.iterdir()), f"{exe} {flag} initialised rclpy"
    if exe in ("plant", "controller", "recorder", "markers", "player"):
        text = p.stdout
        from tslip_vp.ros.entry import parameters_of
        for name, (default, _) in parameters_of(exe).items():
            assert re.search(rf"^  {re.escape(name)}\s+= ", text, re.M), f"{exe}: {name}"
        assert "topics" in text and "exit status" in text
        if exe == "plant":
            assert "model.k" in text and "[N/m]" in text and "= 20000.0" in text
    if exe == "bringup":            # `ros2 run tslip_vp bringup` is `./tslip-vp run`
        run = subprocess.run([sys.executable, "-m", "tslip_vp.cli", "run", "--help"],
                             capture_output=True, text=True, timeout=60, env=e)
        assert p.stdout.split("\n", 1)[1] == run.stdout.split("\n", 1)[1] and "--schedule" in p.stdout
    # the same executable without --help does load rcl (the check above can fail)
    if exe == "plant":
        p = subprocess.run([str(_lib() / exe)], capture_output=True, text=True, timeout=60, env=e)
        assert p.returncode != 0


def test_cli_help_exits_0():
    p = subprocess.run([sys.executable, "-m", "tslip_vp.cli", "--help"], capture_output=True,
                       text=True, timeout=60, cwd=REPO)
    assert p.returncode == 0 and "simulate" in p.stdout and "run" in p.stdout


# -- parameters through the parameter services -------------------------------------------------
class ParamClient:
    """The calls `ros2 param list/describe/get/set` make, from a node of this process."""

    def __init__(self, spin, fqn):
        from rcl_interfaces.srv import (DescribeParameters, GetParameters, ListParameters,
                                        SetParameters)
        self.node = spin.add(__import__("rclpy").create_node(
            f"param_client_{os.getpid()}_{fqn.rsplit('/', 1)[-1]}", context=spin.context))
        self.fqn = fqn
        self.srv = {n: self.node.create_client(t, f"{fqn}/{n}") for n, t in (
            ("list_parameters", ListParameters), ("describe_parameters", DescribeParameters),
            ("get_parameters", GetParameters), ("set_parameters", SetParameters))}

    def call(self, name, **fields):
        import threading
        cli = self.srv[name]
        assert cli.wait_for_service(timeout_sec=60), f"no {self.fqn}/{name}"
        req = cli.srv_type.Request(**fields)
        done = threading.Event()
        fut = cli.call_async(req)
        fut.add_done_callback(lambda f: done.set())
        assert done.wait(60), f"{self.fqn}/{name} did not answer"
        return fut.result()

    def names(self):
        return sorted(self.call("list_parameters").result.names)

    def describe(self, names):
        return self.call("describe_parameters", names=names).descriptors

    def get(self, names):
        return [_value(v) for v in self.call("get_parameters", names=names).values]


def _value(v):
    """A ParameterValue as ros2param's get_value gives it (None for an unset one)."""
    field = {1: "bool_value", 2: "integer_value", 3: "double_value", 4: "string_value",
             5: "byte_array_value", 6: "bool_array_value", 7: "integer_array_value",
             8: "double_array_value", 9: "string_array_value"}.get(v.type)
    if field is None:
        return None
    x = getattr(v, field)
    return list(x) if v.type >= 5 else x


def _dump(client) -> dict:
    """`ros2 param dump NODE` as ros2param writes it: list, get, dotted names into nested
    maps, yaml.dump under the node's full name."""
    import yaml
    names = client.names()
    params = {}
    for name, value in zip(names, client.get(names)):
        cur, parts = params, name.split(".")
        for p in parts[:-1]:
            cur = cur.setdefault(p, {})
        cur[parts[-1]] = value
    return yaml.dump({client.fqn: {"ros__parameters": params}}, default_flow_style=False)


class WaitingPair:
    """A plant and a controller of one namespace that wait (discovery never completes: the
    plant waits for a subscriber nobody has) so their parameters can be read."""

    def __init__(self, tmp_path, name, params_file: bool = True):
        """params_file False: no parameter file, the two waiting settings as -p (the nodes'
        own defaults, as `ros2 run tslip_vp plant` declares them)."""
        from ros_harness import scenario
        from tslip_vp.ros.launch import NodeProcess, executable, params_file_for, ros_args
        from tslip_vp.ros.monitor import BackgroundSpin
        self.ns = unique_ns(name)
        # the controller waits as long (its 30 s for a State of tick 0 could otherwise run
        # out while the plant starts, and its parameters go with it)
        wait = {"plant": {"transport.wait_for": ["state:9"], "transport.discovery_timeout": 300.0},
                "controller": {"transport.discovery_timeout": 300.0}}
        self.scenario = scenario(tmp_path, name, n_steps=6) if params_file else None
        pf = params_file_for(self.scenario, tmp_path, self.ns, **wait) if params_file \
            else None
        args = {n: ros_args(pf, self.ns, clock_remap=n == "controller",
                            params=None if params_file else wait[n])
                for n in ("plant", "controller")}
        self.procs = [NodeProcess(n, executable(n) + args[n],
                                  env=env(), stdout=open(tmp_path / f"{n}.waiting.out", "w"),
                                  stderr=subprocess.STDOUT) for n in ("plant", "controller")]
        from tslip_vp.ros.monitor import EpisodeMonitor
        self.spin = BackgroundSpin(DOMAIN_ID)
        mon = self.spin.add(EpisodeMonitor("test_monitor", namespace=self.ns,
                                           context=self.spin.context))
        self.spin.start()
        # a node's parameter services are in the graph from its first line on, but answered
        # only once it has started (its kernel loaded: minutes with numba's cache cold on a
        # busy machine): wait for the nodes to say they are up, then call. The plant's first
        # status comes after its warm-up, the controller's hip_torque writer after its own.
        up = lambda: mon.status is not None and mon.count_publishers(  # noqa: E731
            f"{self.ns}/hip_torque") > 0
        if not mon.wait_for(up, 120.0):
            self.close()
            raise AssertionError(
                f"the pair did not finish starting in 120 s (plant status: {mon.status}; "
                f"controller publishing: {mon.count_publishers(f'{self.ns}/hip_torque') > 0})\n"
                + "".join((tmp_path / f"{n}.waiting.out").read_text()
                          for n in ("plant", "controller")))
        self.clients = {n: ParamClient(self.spin, f"{self.ns}/{n}")
                        for n in ("plant", "controller")}

    def close(self):
        from tslip_vp.ros.launch import stop_all
        self.spin.close()
        stop_all(self.procs)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def test_each_parameter_has_its_own_descriptor(tmp_path):
    """Through the parameter services of a pair started with no parameter file (what
    `ros2 run tslip_vp plant` then `ros2 param describe` shows)."""
    with WaitingPair(tmp_path, "describe", params_file=False) as pair:
        _check_descriptors(pair.clients)


TYPES = [(bool, 1), (int, 2), (float, 3), (str, 4)]   # rcl_interfaces/msg/ParameterType


def _type_of(v) -> int:
    if isinstance(v, list):
        inner = {_type_of(x) for x in v}
        return 5 + inner.pop() if len(inner) == 1 else 8    # BOOL_ARRAY = 6, ...
    return next(code for t, code in TYPES if isinstance(v, t))


def _check_descriptors(clients):
    """Every declared parameter (rclpy's own aside) has its own descriptor: its name, a
    description (with units for a number), its type; a range only on the three closed
    ranges of the core; read-only only where a change could never take effect."""
    rclpy_own = {"use_sim_time", "start_type_description_service"}
    for role, client in clients.items():
        names = [n for n in client.names() if n not in rclpy_own]
        assert len(names) > 20 and "model.k" in names
        descs = dict(zip(names, client.describe(names)))
        values = dict(zip(names, client.get(names)))
        texts = set()
        for name in names:
            d = descs[name]
            assert d.name == name, f"{role} {name}: the descriptor is {d.name!r}'s"
            assert len(d.description) > 10, f"{role} {name}: no description"
            texts.add(d.description)
            v = values[name]
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                assert re.search(r"\[[^\]]+\]", d.description), f"{name}: no unit in " \
                                                                 f"{d.description!r}"
            assert d.type != 5, f"{role} {name}: declared a byte array (an empty list)"
            if v is not None:
                assert d.type == _type_of(v), (name, d.type, v)
            else:
                assert d.type == 0 and "unset" in d.description, name
            if name in {"sim.theta_min", "sim.theta_max", "theta_td"}:
                (r,) = d.floating_point_range
                assert (r.from_value, r.to_value) == (0.0, math.pi)
            else:
                assert not d.floating_point_range and not d.integer_range, name
            # a change of these could never take effect: each is read once, at start
            fixed = {"transport.discovery_timeout", "transport.history_depth",
                     "transport.expect_recorder", "transport.recorder_window",
                     "transport.recorder_timeout", "transport.dds_filters",
                     "transport.cpu_latency_us", "transport.cpu"}
            assert d.read_only == ((role == "plant" and name in fixed)
                                   or (role == "controller" and name.startswith("transport."))), \
                (role, name)
        assert len(texts) == len(names)       # not one descriptor for every name
    assert "[N/m]" in clients["plant"].describe(["model.k"])[0].description
    # a descriptor never refuses what the core accepts: an integer for a double, theta_td
    # at the end of its closed range; and rclpy's range refusal names the parameter
    from rclpy.parameter import Parameter
    c = clients["controller"]
    ok = c.call("set_parameters", parameters=[
        Parameter("theta_td", value=math.pi).to_parameter_msg()]).results[0]
    assert ok.successful, ok.reason
    ok = clients["plant"].call("set_parameters", parameters=[
        Parameter("model.k", value=20000).to_parameter_msg()]).results[0]
    assert ok.successful, ok.reason
    bad = c.call("set_parameters", parameters=[
        Parameter("theta_td", value=3.5).to_parameter_msg()]).results[0]
    assert not bad.successful and "theta_td" in bad.reason


def test_param_dump_loads_back_and_gives_the_same_run(tmp_path):
    """`ros2 param dump` of both nodes (unset lists dump as null), fed back with
    --params-file to a new pair in the same namespace: the run equals the in-process run
    of the original scenario, bit for bit."""
    from ros_harness import assert_bit_equal
    with WaitingPair(tmp_path, "dump") as pair:
        text = "".join(_dump(c) for c in pair.clients.values())
        scenario_path = pair.scenario
    assert "heights: null" in text          # what used to crash the nodes
    dump = tmp_path / "ros2_param_dump.yaml"
    dump.write_text(text)
    ref = reference(scenario_path)
    with Sim(tmp_path, dump, "dump") as sim:       # the same namespace: unique_ns("dump")
        final = sim.wait_final()
        assert final.status == ref.summary.status == "completed", sim.log("plant")
        assert_bit_equal(sim, ref)


# -- starts of the installed executables --------------------------------------------------------
def _summaries_equal_reference(mon, ref):
    from tslip_vp.ros.convert import bits, summary_to_result
    import dataclasses
    assert mon.wait_for(lambda: len(mon.summaries) >= len(ref.results), 30.0)
    got = [summary_to_result(m) for m in mon.summaries]
    assert len(got) == len(ref.results)
    for a, b in zip(got, ref.results):
        assert bits(dataclasses.astuple(a)) == bits(dataclasses.astuple(b)), a.step


def _start_pair(tmp_path, ns, plant_args, controller_args):
    from tslip_vp.ros.launch import NodeProcess
    from tslip_vp.ros.monitor import BackgroundSpin, EpisodeMonitor
    spin = BackgroundSpin(DOMAIN_ID)
    mon = spin.add(EpisodeMonitor("test_monitor", namespace=ns, context=spin.context))
    spin.start()

    def start(n, a):
        return NodeProcess(n, [str(_lib() / n)] + a, env=env(),
                           stdout=open(tmp_path / f"{n}.log", "w"), stderr=subprocess.STDOUT)
    # the plant waits for its controller, not for this monitor: the controller starts once
    # the plant's status writer has matched this monitor's reader, so no tick (and no final
    # status) can come before (a 12-step run could otherwise end and its plant exit before
    # discovery completed). Matching is one-sided: the monitor's readers seeing the plant's
    # writers (plant_matched) does not say the writers have matched the readers; the plant's
    # latched first status arriving does (a writer sends only to readers it has matched)
    procs = [start("plant", plant_args)]
    if not mon.wait_for(lambda: mon.plant_matched() and mon.status is not None, 60.0):
        from tslip_vp.ros.launch import stop_all
        stop_all(procs)
        spin.close()
        raise AssertionError("the monitor did not discover the plant\n"
                             + (tmp_path / "plant.log").read_text())
    procs.append(start("controller", controller_args))
    return spin, mon, procs


def _finish(tmp_path, spin, mon, procs, timeout=300):
    from tslip_vp.ros.launch import stop_all
    try:
        logs = lambda: "\n".join((tmp_path / f"{p.name}.log").read_text() for p in procs)  # noqa
        for p in procs:
            assert p.wait(timeout) is not None, f"{p.name} did not exit\n{logs()}"
        assert [p.returncode for p in procs] == [0, 0], logs()
        assert mon.wait_for(lambda: mon.final is not None, 30.0), \
            (f"{logs()}\nmonitor: {len(mon.statuses)} statuses, the last {mon.status}; its "
             f"receiving stopped: {spin.error or 'no'}")
        return mon.final
    finally:
        stop_all(procs)
        spin.close()


def test_no_argument_start_runs_the_default_episode(tmp_path):
    """`ros2 run tslip_vp plant` and `controller` with no parameter at all (only a namespace
    to keep this test's graph apart): the default scenario's episode, every step summary
    equal to the in-process run of config/default.yaml."""
    ns = unique_ns("noargs")
    spin, mon, procs = _start_pair(tmp_path, ns, ["--ros-args", "-r", f"__ns:={ns}"],
                                   ["--ros-args", "-r", f"__ns:={ns}"])
    ref = reference(REPO / "config" / "default.yaml")
    final = _finish(tmp_path, spin, mon, procs)
    assert (final.status, final.steps) == ("completed", 60) and final.steps == ref.summary.steps
    _summaries_equal_reference(mon, ref)


def test_namespaced_start_with_the_installed_parameter_file(tmp_path):
    """Both nodes with -r __ns:=/X --params-file <share>/config/default.yaml and a -p after
    it: the file applies in the namespace and the -p overrides it."""
    import dataclasses
    from tslip_vp.config import load_scenario, write_scenario
    installed = _share() / "config" / "default.yaml"
    assert installed.is_file()
    ns = unique_ns("installed")
    args = ["--ros-args", "-r", f"__ns:={ns}", "--params-file", str(installed)]
    spin, mon, procs = _start_pair(tmp_path, ns, args + ["-p", "n_steps:=12"],
                                   args + ["-r", f"/clock:={ns}/clock"])
    sc = dataclasses.replace(load_scenario(installed), n_steps=12)
    ref = reference(write_scenario(sc, tmp_path / "ref.yaml"))
    final = _finish(tmp_path, spin, mon, procs)
    assert (final.status, final.steps) == ("completed", 12)
    _summaries_equal_reference(mon, ref)
    # the latched episode_status stays current mid-run: republished at every apex (KEEP_LAST
    # 1: a reader may miss some of the 11, not all of them over a run of seconds)
    running = [m.steps for m in mon.statuses if m.status == "running" and not m.final]
    assert any(0 < n < 12 for n in running) and running == sorted(running), running
    # the first status is out before the plant's warm-up (its controller then waits for it)
    from tslip_vp.ros.topics import WARMING_UP
    assert (mon.statuses[0].status, mon.statuses[0].reason) == ("starting", WARMING_UP)


# -- package metadata ---------------------------------------------------------------------------
# import name -> rosdep key (ROS packages: the same name); None: no rosdep key, pip only
ROSDEP = {"numpy": "python3-numpy", "numba": "python3-numba", "scipy": "python3-scipy",
          "yaml": "python3-yaml", "matplotlib": "python3-matplotlib", "PIL": "python3-pil",
          "pytest": "python3-pytest"}
PIP_ONLY = {"mcap": "mcap", "mcap_ros2": "mcap-ros2-support", "zstandard": "zstandard",
            "cma": "cma", "distributed": "dask[distributed]", "rosbags": "rosbags"}


def _imports(paths):
    out = set()
    std = set(sys.stdlib_module_names)
    # the package itself, and the tests' and benchmarks' own modules
    local = {"tslip_vp"} | {q.stem for d in ("test", "bench") for q in (REPO / d).glob("*.py")}
    for p in paths:
        for n in ast.walk(ast.parse(p.read_text())):
            if isinstance(n, ast.Import):
                mods = [a.name for a in n.names]
            elif isinstance(n, ast.ImportFrom) and n.level == 0 and n.module:
                mods = [n.module]
            else:
                continue
            out |= {m.split(".")[0] for m in mods} - std - local
    return out


def test_package_xml_declares_every_import():
    root = ET.parse(REPO / "package.xml").getroot()
    deps = {tag: {e.text.strip() for e in root.iter(tag)}
            for tag in ("exec_depend", "depend", "build_depend", "test_depend")}
    run = deps["exec_depend"] | deps["depend"]
    readme = (REPO / "README.md").read_text()
    pip_line = next((ln for ln in readme.splitlines() if ln.strip().startswith("pip install")
                     and "mcap" in ln), "")
    for where, paths, declared in [
            ("package", list((REPO / "tslip_vp").rglob("*.py")) + list((REPO / "launch").glob("*.py")),
             run),
            ("tests", list((REPO / "test").glob("*.py")), run | deps["test_depend"])]:
        for mod in sorted(_imports(paths)):
            if mod in PIP_ONLY:
                assert PIP_ONLY[mod] in pip_line, f"{where} imports {mod}: no rosdep key, and " \
                                                  f"the README's pip install line lacks it"
                assert ROSDEP.get(mod) not in declared
            else:
                key = ROSDEP.get(mod, mod)
                assert key in declared, f"{where} imports {mod}: package.xml lacks {key}"
    # nothing declared that nothing imports (launch's CLI is the one tool, not an import)
    used = {ROSDEP.get(m, m) for m in _imports(list((REPO / "tslip_vp").rglob("*.py"))
                                               + list((REPO / "launch").glob("*.py")))}
    assert run - used - {"std_msgs", "geometry_msgs", "ros2launch"} == set(), run - used


def test_readme_workspace_command_builds_both_packages(tmp_path):
    """The README's one colcon command, in a fresh workspace with the repo in ws/src/: colcon
    finds both packages, the messages first (what `colcon build` with those arguments
    builds, in that order). ./setup builds the same two packages with the same base paths
    (the repo at '.') and the suite runs on its install, so the build itself is tested by
    every other test; a second full rosidl build here would cost ~25 s of CI."""
    readme = (REPO / "README.md").read_text()
    m = re.search(r"^\s*(colcon build [^\n]*--base-paths src/tslip_vp [^\n]*)$", readme, re.M)
    assert m, "the README has no `colcon build ... --base-paths src/tslip_vp ...` line"
    args = m.group(1).split()[2:]
    ws = tmp_path / "ws"
    src = ws / "src" / "tslip_vp"
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                           cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    for f in files:
        if (REPO / f).is_file():
            (src / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / f, src / f)
    colcon = Path(sys.prefix) / "bin" / "colcon"
    e = {k: v for k, v in os.environ.items() if not k.startswith(("COLCON", "AMENT", "CMAKE"))}
    p = subprocess.run([str(colcon), "list", "--topological-order", *args], cwd=ws, env=e,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    found = [ln.split("\t") for ln in p.stdout.splitlines() if ln.strip()]
    assert found == [["tslip_vp_msgs", "src/tslip_vp/msg_defs/tslip_vp_msgs", "(ros.ament_cmake)"],
                     ["tslip_vp", "src/tslip_vp", "(ros.ament_python)"]], p.stdout
    # ./setup: the same base paths, relative to the repo
    setup = (REPO / "setup").read_text()
    sm = re.search(r"--base-paths ([^\n\\]+)", setup)
    assert sm, "./setup's colcon build names no --base-paths"
    bases = [a for a in args if not a.startswith("-")]
    assert sorted(sm.group(1).split()) == sorted(
        os.path.relpath(b, "src/tslip_vp") for b in bases), (sm.group(1), bases)
    from ament_index_python.packages import get_package_share_directory
    for pkg in ("tslip_vp", "tslip_vp_msgs"):
        assert Path(get_package_share_directory(pkg)).is_dir()
    assert (_share() / "launch" / "tslip_vp.launch.py").is_file()
