"""Bringup (`ros2 run tslip_vp bringup`, `./tslip-vp run`): one simulation over DDS.

Starts the plant and the controller as separate processes for a scenario file,
waits for DDS discovery, prints the per-step table as the plant's
StepSummary messages arrive (this process subscribes to step_summary and
episode_status), and stops everything at the end, also on Ctrl-C/SIGTERM
(children run in their own process groups and are stopped by their PIDs).

Order: plant and controller start together; the plant waits (transport.wait_for)
until this process and the controller subscribe before tick 0, so no step
summary is missed.

ROS_DOMAIN_ID: if it is not set (nor --domain-id), bringup takes a free private
one (1..101) under an OS lock it holds for the run (and its nodes with it: the
domain is free again only when the last of them has exited), with
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, so two bringups on one machine never
cross-talk; it prints the id, and refuses to start (exit 2) when none is free.
Set ROS_DOMAIN_ID to attach other tools (a recorder, `ros2 topic echo`) to the run.

The nodes die with bringup however it dies (a parent-death signal, see
ros/common.py die_with_parent); a temporary folder a killed bringup left behind
is removed by the next one.

Exit status: the plant's: 0 completed, 1 fall or damping limit, 2 error; with --record
also 2 when BAG cannot be a new bag (checked before any node starts) or when the
recording is not the whole run (the recorder died: RECORDING.md, "A recorder that dies";
or the markers node died: said on stderr, with its last line under --quiet).
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import signal
import sys
import time
from pathlib import Path
from typing import List, Optional, Sequence

# [s] how long the plant may take to see a dead controller leave the graph (its
# participant lease, 2 s with ros/fastdds_profile.xml) before bringup stops it
CONTROLLER_LOST_WAIT = 5.0


def recorder_command(bag_path, namespace: str, scenario, run_id: int = 0,
                     out_dir=None) -> Optional[List[str]]:
    """The recorder's command line as bringup starts it (simulation_nodes' recorder; its
    override file goes to out_dir, default the temp folder); None without the recorder.
    run_id: its progress is for this run's plant (which trusts no other)."""
    import tempfile
    from .ros.launch import node_command, simulation_nodes
    if importlib.util.find_spec("tslip_vp.ros.recorder_node") is None:
        return None
    spec = next(s for s in simulation_nodes(scenario, namespace, record=bag_path,
                                            run_id=run_id)
                if s.name == "recorder")
    return node_command(spec, out_dir or tempfile.gettempdir())


def setup_environment(env: dict, domain_id: Optional[int] = None):
    """(env, lease): ROS_DOMAIN_ID = domain_id, else $ROS_DOMAIN_ID, else a free private
    one held under a lock (the DomainLease; raises launch.NoFreeDomain when none is free)
    with localhost discovery."""
    from .ros.launch import allocate_domain
    env, lease = dict(env), None
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    if not env.get("ROS_DOMAIN_ID"):
        lease = allocate_domain()
        env["ROS_DOMAIN_ID"] = str(lease.domain_id)
        env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return env, lease


def bringup(scenario=None, namespace: str = "", transport_mode: Optional[str] = None,
            steps: Optional[int] = None, domain_id: Optional[int] = None, every: int = 1,
            csv: Optional[str] = None, record: Optional[str] = None,
            timeout: Optional[float] = None, out=None, plant_params: Optional[dict] = None,
            quiet: bool = False, gif: bool = False, cpu: Optional[int] = None) -> int:
    out = out or sys.stdout
    if cpu is not None:
        # the nodes' own check, once and before any starts (else each node refuses it and
        # bringup could only say that they exited without a final status)
        from .core.params import ParameterError
        from .ros.common import check_cpu
        try:
            check_cpu({"transport.cpu": cpu})
        except ParameterError as e:
            print(f"bringup: --cpu: {e}", file=sys.stderr)
            return 2
    if record:
        # first (quick: before the scenario and numba load), before any node starts: a
        # target that cannot be a new bag is one line, status 2
        from .bag import BagError, check_new_bag
        try:
            check_new_bag(record)
        except BagError as e:
            print(f"bringup: --record: {e}", file=sys.stderr)
            return 2

    from .config import ConfigError, default_scenario_path, load_scenario
    from .ros.launch import normalize_namespace
    scenario = Path(scenario) if scenario else default_scenario_path()
    try:
        sc = load_scenario(scenario, normalize_namespace(namespace))
        if sc.sim.mode != "sampled":
            raise ConfigError(f"{str(scenario)!r}: parameter 'sim.mode' = {sc.sim.mode!r}: the "
                              "plant node runs 'sampled' only (continuous: ./tslip-vp simulate)")
    except ConfigError as e:
        print(f"bringup: {e}", file=sys.stderr)
        return 2
    if steps is not None and steps < 1:
        print(f"bringup: --steps {steps}: must be >= 1", file=sys.stderr)
        return 2
    n_steps = steps or sc.n_steps

    from .ros.launch import NoFreeDomain
    try:
        env, lease = setup_environment(os.environ, domain_id)
    except NoFreeDomain as e:
        print(f"bringup: {e}", file=sys.stderr)
        return 2
    # the nodes hold the domain's lock too: it is free only once the last of them is gone
    keep = (lease.fd,) if lease is not None else ()
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")
                       if k in env})
    from .analysis.table import CsvRows, header, row
    from .ros import topics as T
    from .ros.common import StopFlag, init_rclpy, shutdown_rclpy
    from .ros.convert import summary_to_result
    from .ros.launch import NodeProcess, OwnedTmpDir, node_command, simulation_nodes, stop_all
    from .ros.monitor import EpisodeMonitor
    from .ros.realtime import realtime_text
    from rclpy.executors import SingleThreadedExecutor

    ns = normalize_namespace(namespace)
    stop = StopFlag()
    # constant memory however long the run: the rows are printed and written as they come
    last = {"step": None, "n": 0}
    try:
        csv_rows = CsvRows(csv) if csv else None
    except OSError as e:
        print(f"bringup: cannot write the per-step table --csv {csv}: {e.strerror}",
              file=sys.stderr)
        return 2

    def on_summary(msg):
        r = summary_to_result(msg)
        last["step"] = r.step
        last["n"] += 1
        if csv_rows is not None:
            csv_rows.write(r)
        if r.step % every == 0 or not r.valid:
            out.write(row(r) + "\n")
            out.flush()

    procs: List[NodeProcess] = []
    tmp = OwnedTmpDir("tslip_vp_bringup_")
    # --quiet: the nodes' output goes to a file, shown only if a node fails
    child_log = Path(tmp.name) / "nodes.log" if quiet else None
    child_out = open(child_log, "w") if quiet else None
    init_rclpy([])
    # one identity for the run, given to every node it starts before any discovery: the
    # controller answers only this plant, this process shows only this run's messages
    run_id = T.new_id()
    monitor = EpisodeMonitor("bringup", namespace=ns, on_summary=on_summary, run_id=run_id,
                             keep=False)
    executor = SingleThreadedExecutor()
    executor.add_node(monitor)
    code = 2
    recorder = None
    # why the recorder stopped recording / the markers node drawing before the end
    lost = dict.fromkeys(HELPERS)
    try:
        pp = dict(plant_params or {})
        pp["transport.run_id"] = run_id
        if steps:
            pp["n_steps"] = int(steps)
        print(f"bringup: {scenario} ({n_steps} steps, {transport_mode or 'lockstep'}"
              f"{', namespace ' + ns if ns else ''}) on ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}, "
              f"run_id {run_id}", file=out, flush=True)
        if record and importlib.util.find_spec("tslip_vp.ros.recorder_node") is None:
            print("bringup: --record: the recorder node is not available", file=sys.stderr)
            return 2
        specs = simulation_nodes(scenario, ns, transport=transport_mode, record=record,
                                 plant=pp, run_id=run_id, monitor=True, cpu=cpu)
        for spec in specs:
            procs.append(NodeProcess(spec.name, node_command(spec, tmp.name), env=env,
                                     stdout=child_out, stderr=child_out, pass_fds=keep))
        plant = next(p for p in procs if p.name == "plant")
        ctrl = next(p for p in procs if p.name == "controller")
        recorder = next((p for p in procs if p.name == "recorder"), None)
        helpers = [p for p in procs if p.name in HELPERS]
        # the plant waits (transport.wait_for) for this process and the controller
        out.write(header() + "\n")
        out.flush()
        t_run = time.monotonic()
        sig = signal.SIGTERM        # stops the plant early; a signal bringup got is passed on
        early = False
        ctrl_gone = None
        while True:
            executor.spin_once(timeout_sec=0.05)
            now = time.monotonic()
            if stop:
                print(f"bringup: {stop.name}: stopping the nodes", file=sys.stderr)
                sig, early = stop.signum, True
                break
            if monitor.final is not None or plant.poll() is not None:
                break
            if not monitor.plant_matched() and now - t_run > 60:
                print("bringup: the plant was not discovered in 60 s", file=sys.stderr)
                early = True
                break
            if ctrl.poll() is not None:
                if not monitor.bound():
                    print(f"bringup: the controller exited with status {ctrl.returncode} "
                          "before the episode began: stopping the plant", file=sys.stderr)
                    early = True
                    break
                # during the episode the plant sees its controller leave the graph and ends
                # the episode itself, saying so (controller lost)
                ctrl_gone = ctrl_gone or now
                if now - ctrl_gone > CONTROLLER_LOST_WAIT:
                    print(f"bringup: the controller exited with status {ctrl.returncode} and the "
                          f"plant did not end the episode within {CONTROLLER_LOST_WAIT} s: "
                          "stopping it", file=sys.stderr)
                    early = True
                    break
            for p in helpers:
                # the markers node exits 0 by itself once the state publisher has gone (the
                # plant's end); the recorder, at the end of the episode
                if lost[p.name] is not None or p.poll() is None or (
                        p.name == "markers" and p.returncode == 0):
                    continue
                lost[p.name] = _exit_text(p.returncode)
                what, goes_on = HELPERS[p.name]
                said = f"bringup: {what} {lost[p.name]}"
                if last["step"] is None and not monitor.running:
                    # before tick 0 (it refused the bag, or failed to start): nothing to save,
                    # and the plant would wait for its subscriptions until its timeout
                    print(f"{said} before the run started{_last_line(child_log, p.name + ': ')}"
                          ": stopping", file=sys.stderr)
                    early = True
                    break
                # RECORDING.md: the run goes on (unrecorded); the bag is repaired at the end
                print(f"{said} after step {last['step'] or 0}: {goes_on}", file=sys.stderr,
                      flush=True)
            if early:
                break
            if timeout is not None and now - t_run > timeout:
                print(f"bringup: no end of the episode after {timeout} s: stopping", file=sys.stderr)
                early = True
                break
        # let the plant finish on its own, collect the last summaries and the final status
        deadline = time.monotonic() + (10.0 if not early else 0.0)
        while plant.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if plant.poll() is None:
            # stopped early: the plant publishes a final status saying which signal stopped it
            plant.send_signal(sig)
            t_stop = time.monotonic()
            while plant.poll() is None and time.monotonic() - t_stop < 5.0:
                executor.spin_once(timeout_sec=0.05)
        # a recorder closes its bag by itself at the end of the episode
        rec = [p for p in procs if p.name == "recorder"]
        while rec and rec[0].poll() is None and time.monotonic() < deadline + 10.0 and not stop:
            executor.spin_once(timeout_sec=0.05)
        stop_all(procs)
        t_end = time.monotonic()
        while monitor.final is None and time.monotonic() - t_end < 1.0:
            executor.spin_once(timeout_sec=0.05)
        # every step summary of the episode, not just those taken before its final status
        # (another topic: DDS orders nothing across topics); the plant had them acknowledged
        # before it exited, so they are in this process's reader
        while (monitor.final is not None and last["n"] < _summaries(monitor.final)
               and time.monotonic() - t_end < 5.0):
            executor.spin_once(timeout_sec=0.05)
        final = monitor.final
        rc = plant.returncode
        if child_log is not None and (rc not in (0, 1) or any(
                p.returncode not in (0, None, -2, -15) for p in procs)):
            child_out.flush()
            tail = child_log.read_text().splitlines()[-20:]
            if tail:
                print("bringup: the nodes' last output:\n  " + "\n  ".join(tail), file=sys.stderr)
        code = rc if rc in (0, 1, 2) else 2
        for p in helpers:
            # a recorder ends by itself (0); a markers node may be stopped by stop_all
            fine = (0,) if p is recorder else (0, None, -signal.SIGINT, -signal.SIGTERM)
            if lost[p.name] is None and p.returncode not in fine:
                lost[p.name] = _exit_text(p.returncode)
        if final is not None:
            print(f"\n{final.status}{': ' + final.reason if final.reason else ''} after "
                  f"{final.steps} steps, {final.sim_time:.3f} s simulated, {final.ticks} ticks in "
                  f"{final.wall_time:.2f} s ({final.mode}); commands: {final.commands_refused} "
                  f"refused, {final.commands_foreign} of strangers refused; "
                  f"{realtime_text(final)}",
                  file=out, flush=True)
        elif rc is not None and rc < 0:
            print(f"\nbringup: the plant was killed by {signal.Signals(-rc).name}, without a "
                  "final status", file=out, flush=True)
        else:
            print(f"\nbringup: the plant exited with status {rc} without a final status",
                  file=out, flush=True)
        if csv_rows is not None:
            csv_rows.close()
            print(f"per-step table written to {csv}", file=out)
        if recorder is not None:
            ok = _finish_bag(record, lost["recorder"], final, gif, out)
            code = code if ok else 2
        if lost.get("markers") is not None:
            # its marker arrays are part of what --record promises (RECORDING.md)
            print(f"bringup: the markers node {lost['markers']}: the bag's markers are not the "
                  "whole run", file=sys.stderr)
            code = 2
        return code
    finally:
        if csv_rows is not None:
            csv_rows.close()
        stop_all(procs, grace=3.0)
        if child_out is not None:
            child_out.close()
        executor.shutdown()
        monitor.destroy_node()
        shutdown_rclpy()
        tmp.cleanup()
        if lease is not None:
            lease.release()


# the recording's helper nodes: what bringup calls each, what goes on when it dies mid-run
HELPERS = {"recorder": ("the recorder", "the run goes on unrecorded; its bag is repaired at the "
                        "end"),
           "markers": ("the markers node", "the run goes on; the bag has no marker arrays "
                       "after that")}


def _summaries(final) -> int:
    """StepSummaries an episode with this final status published (CONTRACT.md, "Per tick"):
    one per completed step, and one of the step that ended in a fall or the damping limit."""
    return final.steps + (1 if final.status in ("fall", "damping_limit") else 0)


def _exit_text(rc: Optional[int]) -> str:
    if rc is not None and rc < 0:
        try:
            return f"was killed ({signal.Signals(-rc).name})"
        except ValueError:
            return f"was killed (signal {-rc})"
    return f"exited with status {rc}"


def _last_line(log: Optional[Path], prefix: str) -> str:
    """': <the last line starting with prefix>' of the nodes' log (--quiet), else ''."""
    try:
        lines = [l for l in log.read_text(errors="replace").splitlines() if l.startswith(prefix)]
    except (OSError, AttributeError):
        return ""
    return f" ({lines[-1]})" if lines else ""


def _finish_bag(record, lost: Optional[str], final, gif: bool, out) -> bool:
    """After the run: a bag cut short (its recorder died) is repaired in place and what it
    holds is said; then the table and figures beside it. False if the recording is not
    the whole run (bringup then exits 2)."""
    from .bag import BagError, open_bag, repair_in_place
    try:
        bag = open_bag(record)
        if bag.recovered:
            print(f"bringup: the bag was not closed (RECOVERED): {repair_in_place(record)}",
                  file=out)
            bag = open_bag(record)
    except BagError as e:
        print(f"bringup: no usable bag at {record}: {e}", file=sys.stderr)
        return False
    if lost is not None:
        states = next((t.count for n, t in bag.topics.items() if n.endswith("/state")), 0)
        total = f" of {final.ticks + 1}" if final is not None else ""
        end = f"{bag.end_ns / 1e9:.3f} s" if bag.end_ns is not None else "nothing"
        print(f"bringup: the recorder {lost} during the run: the bag holds {bag.message_count} "
              f"messages, {states}{total} states, up to {end} of simulation time"
              + (f" (of {final.sim_time:.3f} s)" if final is not None else "")
              + "; the rest of the run is not recorded", file=out)
    from .analysis.report import make_report
    try:
        rep = make_report(record, gif=gif, out=open(os.devnull, "w"))
        print(f"bag: {record}; table and figures: {rep['dir']}"
              + (f"; animation: {rep['gif']}" if rep.get("gif") else ""), file=out)
    except BagError as e:
        print(f"bringup: no report of {record}: {e}", file=sys.stderr)
    return lost is None


def add_arguments(p: argparse.ArgumentParser):
    from .rclyaml import positive_int
    p.add_argument("scenario", nargs="?", default=None,
                   help="scenario parameter file, an overlay on the default scenario "
                   "(default: config/default.yaml)")
    p.add_argument("--steps", type=positive_int, help="override n_steps")
    p.add_argument("--transport", choices=["lockstep", "realtime"],
                   help="transport.mode of the plant (default: lockstep)")
    p.add_argument("--namespace", default="", help="run the simulation under this namespace")
    p.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID, "
                   "else a free private one, locked for the run)")
    p.add_argument("--every", type=positive_int, default=1, help="print every n-th step")
    p.add_argument("--csv", help="also write the per-step table to this CSV file")
    p.add_argument("--record", metavar="BAG", help="also record the run (recorder and markers "
                   "nodes); the table and figures go next to the bag")
    p.add_argument("--gif", action="store_true", help="with --record: also the animation")
    p.add_argument("--timeout", type=float, help="stop after this many seconds of wall time")
    p.add_argument("--quiet", action="store_true", help="hide the nodes' log output")
    p.add_argument("--cpu", type=int, help="run the plant and the controller both on this CPU "
                   "(transport.cpu; CONTRACT.md, Performance: on the development VM a lockstep "
                   "tick cost about half the CPU so)")


def run_args(args) -> int:
    return bringup(args.scenario, namespace=args.namespace, transport_mode=args.transport,
                   steps=args.steps, domain_id=args.domain_id, every=args.every, csv=args.csv,
                   record=args.record, timeout=args.timeout, quiet=args.quiet, gif=args.gif,
                   cpu=args.cpu)
