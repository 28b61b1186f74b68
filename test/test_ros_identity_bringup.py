"""Issue 9, items 1, 2, 3 and 7 over whole runs: two runs in one namespace, private domains,
orphans of a killed bringup, and the signal a bringup passes on."""
import os
import select
import signal
import subprocess
import sys
import time

from identity_harness import bringup, flock_holders, reference_rows, table_rows
from ros_harness import (LEVEL, Sim, alive, assert_bit_equal, children_of, env, reference,
                         scenario, unique_ns)


def _wait_first_row(p, timeout=90):
    """Read bringup's stdout up to its first table row, with a deadline (select on the pipe,
    never a read that can block); the text read, as lines (the last one maybe partial)."""
    deadline, raw, fd = time.monotonic() + timeout, b"", p.stdout.fileno()
    while True:
        r, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
        chunk = os.read(fd, 4096) if r else b""
        if not chunk:                           # the deadline, or the end of the output
            raise AssertionError("no table row: " + raw.decode(errors="replace"))
        raw += chunk
        lines = raw.decode(errors="replace").splitlines(keepends=True)
        header = False
        for line in lines:
            if line.strip().startswith("step"):
                header = True
            elif header and line.endswith("\n") and line.split()[:1] and line.split()[0].isdigit():
                return lines


def _private_env(**extra):
    e = env()
    e.pop("ROS_DOMAIN_ID", None)          # bringup allocates its own
    e.update(extra)
    return e


def test_a_second_run_in_the_same_namespace_is_refused(tmp_path):
    path = scenario(tmp_path, "twice", n_steps=200, terrain=LEVEL)   # runs until stopped
    ns = unique_ns("twice")
    first = bringup([str(path), "--namespace", ns, "--quiet"])
    try:
        head = _wait_first_row(first)
        second = bringup([str(path), "--namespace", ns, "--quiet"])
        out2, err2 = second.communicate(timeout=120)
        assert second.returncode == 2, out2 + err2
        assert "another plant" in out2 and f"in namespace '{ns}'" in out2, out2 + err2
        assert "one plant per namespace" in out2
        assert first.poll() is None, "the first run did not outlive the second"
        first.send_signal(signal.SIGINT)
        out1, err1 = first.communicate(timeout=60)
    finally:
        first.kill()
    out1 = "".join(head) + out1
    assert first.returncode == 2 and "interrupted by SIGINT" in out1, out1 + err1
    # the first run's table is its own (the second plant's status and summaries are another
    # run's) and equals the engine's, row for row, as far as it got
    rows = table_rows(out1)
    assert rows, out1
    same = scenario(tmp_path, "twice_ref", n_steps=len(rows), terrain=LEVEL)  # same steps
    assert rows == reference_rows(same), out1


def test_two_plants_started_together_one_gives_way(tmp_path):
    """Started within one discovery period: the tie-break (the earlier start, then the lower
    run_id) lets exactly one run. The plants start with their monitors only, so neither can
    tick before the tie-break (each waits for a controller); the winner's controller starts
    once the loser has gone (with both controllers, a loser that gives way early takes its
    controller with it, and the winner, which cannot tell its own watchers from the other
    run's, would wait for readers that have left)."""
    from tslip_vp_msgs.msg import EpisodeStatus
    from tslip_vp.ros.launch import ros_args
    path = scenario(tmp_path, "together", n_steps=6, terrain=LEVEL)
    ref = reference(path)
    for d in ("a", "b"):
        (tmp_path / d).mkdir()
    # the winner's controller and both monitors: all that is left once the loser has gone
    wait = {"transport.wait_for": ["state:3", "contact:3", "step_summary:2"]}
    a = Sim(tmp_path / "a", path, "together", plant_params=wait, controller=False)
    b = Sim(tmp_path / "b", path, "together", plant_params=wait, controller=False)
    try:
        deadline = time.monotonic() + 60
        while a.plant.popen.poll() is None and b.plant.popen.poll() is None \
                and time.monotonic() < deadline:
            time.sleep(0.02)
        loser = a if a.plant.popen.poll() is not None else b
        winner = b if loser is a else a
        assert loser.wait_exit(loser.plant, 1) == 2, (a.log("plant"), b.log("plant"))
        assert winner.plant.popen.poll() is None, winner.log("plant")
        # its sentence (a plant refused before its watchers are matched exits before they
        # get its final status: the log is where it is sure to be)
        text = loser.log("plant")
        assert "another plant" in text and "gives way" in text, text
        assert f"run_id {winner.run_id}" in text and f"namespace '{loser.ns}'" in text
        if loser.mon.final is not None:
            assert loser.mon.final.cause == EpisodeStatus.CAUSE_PLANT_CONFLICT
        winner.controller = winner._start("controller", ros_args(winner.params, winner.ns,
                                                                 clock_remap=True))
        assert winner.wait_exit(winner.plant, 120) == 0, winner.log("plant")
        winner.wait_final(20)
        assert_bit_equal(winner, ref)
        assert winner.wait_exit(winner.controller, 30) == 0
    finally:
        a.close()
        b.close()


def test_the_tie_break_between_two_plants_of_a_namespace_picks_one():
    """Both plants evaluate it on the other's status: whatever each knows, exactly one of them
    gives way; a plant that ticks keeps the namespace over one starting, else the earlier
    start, then the lower run_id."""
    from types import SimpleNamespace
    from tslip_vp_msgs.msg import EpisodeStatus
    from tslip_vp.ros.plant_node import PlantNode

    def status(p):
        m = EpisodeStatus()
        m.code = EpisodeStatus.RUNNING if p.started else EpisodeStatus.STARTING
        m.start_time, m.run_id = p.start_time, p.run_id
        return m

    for sa, sb in ((False, False), (False, True), (True, False), (True, True)):
        for (ta, ra), (tb, rb) in (((1.0, 7), (2.0, 3)), ((2.0, 3), (1.0, 7)),
                                   ((1.0, 3), (1.0, 7)), ((1.0, 7), (1.0, 3))):
            a = SimpleNamespace(started=sa, start_time=ta, run_id=ra)
            b = SimpleNamespace(started=sb, start_time=tb, run_id=rb)
            a_yields = PlantNode._gives_way_to(a, status(b))
            b_yields = PlantNode._gives_way_to(b, status(a))
            assert a_yields != b_yields, (a, b)
            if sa != sb:
                assert a_yields == sb                    # the one not ticking yields
            else:
                assert a_yields == ((tb, rb) < (ta, ra))  # the later, then the higher run_id


# forks until a child's pid has the given residue modulo 101; that child execs the command
_SAME_RESIDUE = r"""
import os, sys
target = int(sys.argv[1])
for _ in range(20000):
    pid = os.fork()
    if pid == 0:
        if os.getpid() % 101 == target:
            os.execv(sys.executable, [sys.executable] + sys.argv[2:])
        os._exit(0)
    _, status = os.waitpid(pid, 0)
    if pid % 101 == target:
        sys.exit(os.waitstatus_to_exitcode(status))     # the command's own exit status
sys.exit(3)
"""


def test_two_bringups_whose_pids_are_equal_modulo_101_get_different_domains(tmp_path):
    """The old private domain, 1 + pid % 101, put these two in one domain: their runs mixed."""
    path = scenario(tmp_path, "residue", n_steps=3, terrain=LEVEL)
    e = _private_env()
    first = bringup([str(path), "--quiet"], environ=e)
    # the second one starts in a forked child whose pid is first's modulo 101
    cmd = [sys.executable, "-c", _SAME_RESIDUE, str(first.pid % 101), "-m", "tslip_vp.cli",
           "run", str(path), "--quiet"]
    second = subprocess.Popen(cmd, env=e, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True)
    outs = []
    for p in (first, second):
        out, err = p.communicate(timeout=180)
        outs.append(out + err)
        assert p.returncode == 0, out + err
    domains = [o.split("ROS_DOMAIN_ID=")[1].split(",")[0] for o in outs]
    assert domains[0] != domains[1], domains
    for o in outs:
        assert table_rows(o) == reference_rows(path), o


def test_bringup_refuses_to_start_when_no_private_domain_is_free(tmp_path):
    from tslip_vp.ros.launch import DOMAIN_LOCK_DIR_ENV, DOMAIN_RANGE, allocate_domain
    leases = [allocate_domain(lock_dir=tmp_path) for _ in range(DOMAIN_RANGE[1] - DOMAIN_RANGE[0] + 1)]
    try:
        path = scenario(tmp_path, "full", n_steps=3, terrain=LEVEL)
        r = subprocess.run([sys.executable, "-m", "tslip_vp.cli", "run", str(path), "--quiet"],
                           env=_private_env(**{DOMAIN_LOCK_DIR_ENV: str(tmp_path)}),
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2, r.stdout + r.stderr
        assert "no free private ROS domain" in r.stderr and "ROS_DOMAIN_ID" in r.stderr
        assert "Traceback" not in r.stderr
    finally:
        for lease in leases:
            lease.release()


def test_the_nodes_of_a_killed_bringup_die_with_it_and_free_its_domain(tmp_path):
    from tslip_vp.ros.launch import DOMAIN_LOCK_DIR_ENV, clean_stale_tmpdirs, domain_lock_dir
    path = scenario(tmp_path, "orphan", n_steps=200, terrain=LEVEL)
    # its temporary folder in a base of its own: any other bringup on the machine (another
    # test run) cleans the stale folders of /tmp when it starts; the domain locks are the
    # machine's, as for every run
    base = tmp_path / "tmp"
    base.mkdir()
    p = bringup([str(path), "--namespace", unique_ns("orphan")],
                environ=_private_env(TMPDIR=str(base),
                                     **{DOMAIN_LOCK_DIR_ENV: str(domain_lock_dir())}))
    try:
        lines = _wait_first_row(p)
        domain = "".join(lines).split("ROS_DOMAIN_ID=")[1].split(",")[0]
        lock = domain_lock_dir() / f"{domain}.lock"
        assert flock_holders(lock) == [p.pid]       # bringup took it; its nodes share it
        kids = children_of(p.pid)
        assert len(kids) >= 2, kids
        tmp_dirs = [d for d in os.listdir(base) if d.startswith(f"tslip_vp_bringup_{p.pid}_")]
        assert len(tmp_dirs) == 1, tmp_dirs
        os.kill(p.pid, signal.SIGKILL)
        t_kill = time.monotonic()
        while any(alive(k) for k in kids) and time.monotonic() - t_kill < 10:
            time.sleep(0.02)
        gone = time.monotonic() - t_kill
        assert not any(alive(k) for k in kids), [k for k in kids if alive(k)]
        assert gone <= 2.0, f"the nodes outlived their bringup by {gone:.2f} s"
    finally:
        p.kill()
        p.communicate()
    # the domain's lock went with the last of them (another run may have taken the domain
    # since: its lock is listed under its own PID); the folder it left is stale
    assert p.pid not in flock_holders(lock), f"domain {domain} is still locked by this run"
    removed = clean_stale_tmpdirs("tslip_vp_bringup_", base)
    assert [d.name for d in removed] == tmp_dirs, removed
    assert not (base / tmp_dirs[0]).exists()


def test_sigterm_to_bringup_is_the_reason_the_plant_gives(tmp_path):
    path = scenario(tmp_path, "term", n_steps=200, terrain=LEVEL)
    p = bringup([str(path), "--namespace", unique_ns("bring_term")])
    try:
        lines = _wait_first_row(p)
        p.send_signal(signal.SIGTERM)
        out, err = p.communicate(timeout=60)
    finally:
        p.kill()
    out = "".join(lines) + out
    assert p.returncode == 2, out + err
    assert "interrupted by SIGTERM" in out, out + err
    assert "SIGINT" not in out
