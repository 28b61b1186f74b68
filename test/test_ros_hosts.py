"""A controller on another host: the plant here, the controller in a network namespace of
its own (its own interfaces and loopback, joined to ours by a veth pair: to DDS, another
machine on the subnet), both with ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET. The run completes
and equals the in-process engine bit for bit. With the profile's user-traffic locator on
127.0.0.1 (fastdds_profile.xml before 2026-12-15) the two discovered each other and no
command ever reached the plant: its reader told the controller to send to 127.0.0.1, the
controller's own loopback (COMMAND_TIMEOUT at tick 0).

Needs root and iproute2 (`ip netns`), as on CI's machine; skipped without them."""
import os
import shutil
import subprocess

import pytest

from ros_harness import DOMAIN_ID, LEVEL, Sim, assert_bit_equal, reference, scenario

PREFIX = "tslip_h"          # netns tslip_h<pid>, veth tslip_h<pid>a (here) / ...b (there)


def _ip(*args, netns=None):
    cmd = ["ip"] + (["netns", "exec", netns, "ip"] if netns else []) + list(args)
    subprocess.run(cmd, check=True, capture_output=True, text=True)


def _remove_stale():
    """Namespaces left by a test run that was killed (its pid is gone)."""
    out = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    for name in (line.split()[0] for line in out.splitlines() if line.strip()):
        pid = name[len(PREFIX):]
        if name.startswith(PREFIX) and pid.isdigit() and not os.path.exists(f"/proc/{pid}"):
            subprocess.run(["ip", "netns", "delete", name], capture_output=True)


@pytest.fixture
def other_host():
    """A network namespace on a /24 of its own (the test run's domain id picks it, so two
    test runs side by side never share one), multicast routed over the veth as on a LAN."""
    if os.geteuid() != 0 or shutil.which("ip") is None:
        pytest.skip("needs root and iproute2 to make a network namespace")
    _remove_stale()
    ns = f"{PREFIX}{os.getpid()}"
    here, there = f"{ns}a"[-15:], f"{ns}b"[-15:]          # interface names: 15 characters
    net = f"10.77.{DOMAIN_ID % 250}"
    try:
        _ip("netns", "add", ns)
        _ip("link", "add", here, "type", "veth", "peer", "name", there)
        _ip("link", "set", there, "netns", ns)
        _ip("addr", "add", f"{net}.1/24", "dev", here)
        _ip("link", "set", here, "up")
        _ip("addr", "add", f"{net}.2/24", "dev", there, netns=ns)
        _ip("link", "set", there, "up", netns=ns)
        _ip("link", "set", "lo", "up", netns=ns)
        _ip("route", "add", "224.0.0.0/4", "dev", there, netns=ns)
        yield ns
    finally:
        subprocess.run(["ip", "link", "delete", here], capture_output=True)
        subprocess.run(["ip", "netns", "delete", ns], capture_output=True)


def test_a_controller_on_another_host_runs_the_plant(tmp_path, other_host, monkeypatch):
    from tslip_vp.ros.launch import executable
    # every participant of the run (this process's monitor too) discovers over the subnet
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")

    def exe(name):
        prefix = ["ip", "netns", "exec", other_host] if name == "controller" else []
        return prefix + executable(name)

    path = scenario(tmp_path, "hosts", n_steps=4, terrain=LEVEL)
    with Sim(tmp_path, path, "hosts", exe=exe) as sim:
        final = sim.wait_final(60)
        assert final.status == "completed", (final.reason, sim.log("plant"), sim.log("controller"))
        assert_bit_equal(sim, reference(path))
