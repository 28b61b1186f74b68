"""`./tslip-vp run --record BAG` checks BAG before any node starts: a path that cannot
be a new bag (unwritable, an existing bag, a folder holding something else) is one line
on stderr and exit status 2 before any node starts, and nothing there is touched; an existing bag
is never reused, and no report is made of it."""
import hashlib
import os
import subprocess
import sys

import pytest

import record_harness as H

from tslip_vp.ros.engine_bag import record_engine  # noqa: E402


def snapshot(root):
    """{relative path: sha256 of the file, or 'dir'} of everything under root (and root)."""
    out = {}
    for base, dirs, files in os.walk(root):
        for d in dirs:
            out[os.path.relpath(os.path.join(base, d), root)] = "dir"
        for f in files:
            p = os.path.join(base, f)
            out[os.path.relpath(p, root)] = hashlib.sha256(open(p, "rb").read()).hexdigest()
    return out


@pytest.fixture(scope="module")
def targets(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("targets")
    record_engine(H.short_scenario(n_steps=2), tmp / "old_bag")
    (tmp / "notes").mkdir()
    (tmp / "notes" / "results.txt").write_text("a user's own files\n")
    return tmp


CASES = {   # target, words of the one line
    "unwritable": (lambda tmp: "/proc/tslip_vp_bag", "cannot be created or written"),
    "an existing bag": (lambda tmp: tmp / "old_bag", "holds a bag, which is never overwritten"),
    "a folder that is no bag": (lambda tmp: tmp / "notes", "not empty and holds no bag"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_record_target_is_refused_before_any_node_starts(targets, case):
    target_of, words = CASES[case]
    target = target_of(targets)
    before = snapshot(targets)
    p = subprocess.run([sys.executable, "-m", "tslip_vp.cli", "run", "--steps", "2",
                        "--record", str(target), "--quiet"],
                       capture_output=True, text=True, timeout=120, env=H.dds_env())
    assert p.returncode == 2, p.stdout + p.stderr
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("bringup: --record: "), p.stderr
    assert words in p.stderr and str(target) in p.stderr and "Traceback" not in p.stderr
    # refused before the nodes were started: bringup prints the domain as it starts them
    # (a bound on `took` would include Python's start-up on a loaded machine)
    assert "ROS_DOMAIN_ID" not in p.stdout
    assert snapshot(targets) == before                # nothing written, no report made
    assert not os.path.exists("/proc/tslip_vp_bag")
