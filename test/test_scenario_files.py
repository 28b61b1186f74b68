"""Scenario files, one rule everywhere (tslip_vp/config.py): an overlay on the default
scenario, sections matched to nodes as rcl matches them, numbers read as rcl reads them,
and every malformed input one line and exit 2 in `simulate`, `run` and the node
executables, never a traceback."""
from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DEFAULT = REPO / "config" / "default.yaml"


def _cli(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "tslip_vp.cli", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout)


def _cli_here(*args):
    """`tslip-vp ARGS` in this process (a malformed input is refused before any node or
    numba loads): (exit code, stdout, stderr); an exception escaping the CLI fails the
    test as the traceback it would print."""
    import contextlib
    import io
    import types
    from tslip_vp.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as e:              # argparse
            code = e.code
    return types.SimpleNamespace(returncode=code, stdout=out.getvalue(), stderr=err.getvalue())


def _write(tmp_path, name, text) -> Path:
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


# -- the overlay rule -------------------------------------------------------------------
def test_a_file_is_an_overlay_on_the_default_scenario(tmp_path):
    from tslip_vp.config import load_scenario
    d = load_scenario(DEFAULT)
    assert d.n_steps == 60 and d.terrain.kind == "step_down" and d.controller.vp_type == "vp_b"
    p = _write(tmp_path, "few.yaml", "/**/plant:\n  ros__parameters:\n    n_steps: 7\n"
               "    terrain: {kind: level}\n/**:\n  ros__parameters:\n    model: {c: 700.0}\n")
    sc = load_scenario(p)
    # what the file sets, and everything else the default scenario's
    assert sc.n_steps == 7 and sc.terrain.kind == "level" and sc.model.c == 700.0
    assert sc.terrain.step_height == d.terrain.step_height
    assert sc.controller == d.controller and sc.initial == d.initial and sc.sim == d.sim
    assert dataclasses.replace(sc.model, c=d.model.c) == d.model


def test_numbers_are_read_as_rcl_reads_them(tmp_path):
    """1e3 is a double (YAML 1.1 would make it a string), quoted stays a string, yes is a
    boolean; the node gets the same values from rcl for the same file."""
    from tslip_vp.config import load_scenario, read_yaml
    from test_ros_convert import rcl_overrides
    text = ("/**/plant:\n  ros__parameters:\n    sim: {tau_max: 5e3, h_max: 1E-3}\n"
            "    terrain: {kind: sequence, heights: [0.0, -1e-1, .5]}\n"
            "/**/controller:\n  ros__parameters:\n    xdot_des: 5.\n    vp_type: 'vp_b'\n")
    p = _write(tmp_path, "num.yaml", text)
    sc = load_scenario(p)
    assert sc.sim.tau_max == 5000.0 and sc.sim.h_max == 1e-3
    assert sc.terrain.heights == (0.0, -0.1, 0.5) and sc.controller.xdot_des == 5.0
    flat = {k: v for k, v in rcl_overrides(["--params-file", str(p)], "plant").items()}
    assert flat["sim.tau_max"] == 5000.0 and flat["terrain.heights"] == [0.0, -0.1, 0.5]
    doc = read_yaml(_write(tmp_path, "kinds.yaml", "a: 1e3\nb: '1e3'\nc: yes\nd: 0x10\ne: 1_000\n"))
    assert doc == {"a": 1000.0, "b": "1e3", "c": True, "d": 16, "e": "1_000"}
    assert rcl_overrides(["--params-file", str(_write(tmp_path, "kinds2.yaml",
                          "/**:\n  ros__parameters:\n    " + "\n    ".join(
                              f"{k}: {v}" for k, v in (("a", "1e3"), ("b", "'1e3'"), ("c", "yes"),
                                                       ("d", "0x10"), ("e", "1_000")))))],
                         "x") == doc


def test_sections_apply_in_any_namespace_and_a_root_section_only_at_the_root(tmp_path):
    from tslip_vp.config import ConfigError, load_scenario, section_matches
    assert section_matches("/**/plant", "/sim1/plant") and section_matches("/**", "/a/b/plant")
    assert section_matches("plant", "/plant") and not section_matches("plant", "/sim1/plant")
    assert section_matches("/sim1/*", "/sim1/controller")
    assert not section_matches("/**/plant", "/sim1/controller")
    root = _write(tmp_path, "root.yaml", "plant:\n  ros__parameters:\n    n_steps: 5\n")
    assert load_scenario(root).n_steps == 5
    with pytest.raises(ConfigError, match=r"'plant' does not apply to /sim1/plant.*'/\*\*/plant'"):
        load_scenario(root, "/sim1")
    # where two sections set a parameter, the later one in the file wins (as in rcl)
    two = _write(tmp_path, "two.yaml", "/**/plant:\n  ros__parameters:\n    n_steps: 5\n"
                 "/sim1/plant:\n  ros__parameters:\n    n_steps: 9\n")
    assert load_scenario(two, "/sim1").n_steps == 9 and load_scenario(two, "/sim2").n_steps == 5


def test_shipped_files_apply_in_any_namespace_and_list_the_model_last():
    """A `-p` after --params-file goes into `/**`; rcl applies sections in the order they first
    appear, so it overrides the file's node sections only if `/**` comes after them."""
    from tslip_vp.config import load_scenario, read_yaml
    for path in [DEFAULT] + sorted((REPO / "config" / "cases").glob("*.yaml")):
        keys = list(read_yaml(path))
        assert keys.index("/**/plant") < keys.index("/**") and \
            keys.index("/**/controller") < keys.index("/**"), path.name
        assert load_scenario(path, "/any/ns") == load_scenario(path), path.name


def test_every_parameter_is_described_with_units_and_no_description_is_stale():
    from tslip_vp import config as C
    from tslip_vp import parameters as P
    for role in C.ROLES:
        for name, default in C.node_defaults(role).items():
            text = C.describe(role, name)
            assert text != name, f"{role} {name}: no description"
            assert re.search(r"\[[^\]]+\]", text) or "'" in text, f"{name}: {text!r}"
    known = C.known_names("plant") | C.known_names("controller") | {"use_sim_time"}
    assert set(P.DESCRIPTIONS) <= known, set(P.DESCRIPTIONS) - known
    assert set(P.RANGES) <= known and {n for _, n in P.READ_ONLY} <= known
    from tslip_vp.ros import topics as T
    assert P.PLANT_TRANSPORT["transport.history_depth"] == T.HISTORY_DEPTH


# -- malformed input: one line naming file / section / parameter, exit 2 ------------------
MALFORMED = [
    # (file name, content, words the message must hold)
    ("empty.yaml", "", ["empty.yaml", "empty"]),
    ("comments.yaml", "# nothing\n", ["comments.yaml", "empty"]),
    ("plnat.yaml", "plnat:\n  ros__parameters:\n    n_steps: 5\n", ["'plnat'", "'plant'"]),
    ("modle.yaml", "/**:\n  ros__parameters:\n    modle:\n      k: 5.0\n",
     ["'modle.k'", "'model.k'", "'/**'"]),
    ("binary.yaml", bytes(range(256)) * 4, ["binary.yaml", "not a text file"]),
    ("heights.yaml", "/**/plant:\n  ros__parameters:\n    terrain:\n      kind: sequence\n"
                     "      heights: [a, b]\n", ["'terrain.heights'", "list of numbers"]),
    ("offset.yaml", "/**/controller:\n  ros__parameters:\n    leg_damping_offset: [a, b, c]\n",
     ["'leg_damping_offset'", "list of numbers"]),
    ("sim5.yaml", "/**/plant:\n  ros__parameters:\n    sim: 5\n", ["'sim'", "group"]),
    ("nsteps.yaml", "/**/plant:\n  ros__parameters:\n    n_steps: -5\n", ["'n_steps'", "-5"]),
    ("syntax.yaml", "/**/plant: [1, 2\n", ["syntax.yaml", "not valid YAML"]),
    ("list.yaml", "- 1\n- 2\n", ["list.yaml", "not a map"]),
    ("noparams.yaml", "/**/plant:\n  n_steps: 5\n", ["'/**/plant'", "ros__parameters"]),
    ("mixed.yaml", "/**/plant:\n  ros__parameters:\n    terrain: {kind: sequence, "
                   "heights: [0, -0.05]}\n", ["'terrain.heights'", "one type"]),
    ("range.yaml", "/**/controller:\n  ros__parameters:\n    theta_td: 4.0\n",
     ["'theta_td'", "4.0"]),
    ("wrongnode.yaml", "/**/plant:\n  ros__parameters:\n    vp_type: vp_a\n",
     ["'vp_type'", "controller"]),
    ("provenance.yaml", "tuning:\n  ros__parameters:\n    seed: 1\n", ["sets no parameter"]),
]


def _one_line_no_traceback(proc, words, where):
    err = proc.stderr.strip()
    assert proc.returncode == 2, f"{where}: exit {proc.returncode}\n{proc.stdout}\n{err}"
    assert "Traceback" not in proc.stderr + proc.stdout, f"{where}: {err}"
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, f"{where}: not one line:\n{err}"
    for w in words:
        assert w in lines[0], f"{where}: {w!r} not in {lines[0]!r}"


@pytest.mark.parametrize("name,content,words", MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_scenario_files_are_exit_2_in_simulate_and_run(tmp_path, name, content,
                                                                  words):
    p = _write(tmp_path, name, content)
    for cmd in ("simulate", "run"):
        _one_line_no_traceback(_cli_here(cmd, str(p)), words, f"{cmd} {name}")


def test_missing_file_and_bad_steps_are_exit_2(tmp_path):
    for cmd in ("simulate", "run"):
        _one_line_no_traceback(_cli_here(cmd, str(tmp_path / "nope.yaml")),
                               ["nope.yaml", "exist"], cmd)
        for steps in ("-5", "0", "1.5"):
            p = _cli_here(cmd, "--steps", steps)
            assert p.returncode == 2, p.stderr
            assert f"--steps: '{steps}' is not an integer >= 1" in p.stderr
    # one real process: what a shell sees (exit code, one line, no traceback) for a binary file
    bad = _write(tmp_path, "binary.yaml", bytes(range(256)) * 4)
    _one_line_no_traceback(_cli("simulate", str(bad)), ["binary.yaml", "not a text file"],
                           "simulate binary.yaml (a process)")
    p = _cli("simulate", "--steps", "3", "--every", "1")
    assert p.returncode == 0 and "completed after 3 steps" in p.stdout, p.stdout + p.stderr


def test_the_nodes_refuse_the_same_files_and_values_with_one_line(tmp_path):
    """The node executables (what `ros2 run` starts), given the malformed files, or values
    on the command line that used to crash: exit 2, one line, no traceback."""
    from ament_index_python.packages import get_package_prefix
    lib = Path(get_package_prefix("tslip_vp")) / "lib" / "tslip_vp"
    env = dict(os.environ, ROS_DOMAIN_ID=str(1 + (os.getpid() + 7) % 101),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    ns = f"/malformed_{os.getpid()}"

    def node(exe, *ros):
        return subprocess.run([str(lib / exe), "--ros-args", "-r", f"__ns:={ns}", *ros],
                              capture_output=True, text=True, timeout=120, env=env)

    cases = [(n, c, w) for n, c, w in MALFORMED
             if n in ("empty.yaml", "plnat.yaml", "binary.yaml", "syntax.yaml", "mixed.yaml")]
    for name, content, words in cases:
        p = _write(tmp_path, name, content)
        _one_line_no_traceback(node("plant", "--params-file", str(p)), words, f"plant {name}")
    _one_line_no_traceback(node("controller", "--params-file", str(tmp_path / "nope.yaml")),
                           ["nope.yaml", "exist"], "controller missing file")
    # values that reach the node: the message names the parameter
    for exe, args, words in [
            ("plant", ["-p", "terrain.heights:=abc"], ["'terrain.heights'", "list of numbers"]),
            ("controller", ["-p", "leg_damping_offset:=abc"],
             ["'leg_damping_offset'", "list of numbers"]),
            ("plant", ["-p", "modle.k:=5.0"], ["'modle.k'", "'model.k'"]),
            ("controller", ["-p", "theta_td:=4.0"], ["'theta_td'", "range"]),
            ("plant", ["--params-file", str(_write(tmp_path, "root.yaml",
                       "plant:\n  ros__parameters:\n    n_steps: 3\n"))],
             ["'plant'", "does not apply", "/**/plant"])]:
        proc = node(exe, *args)
        err = proc.stderr.strip()
        assert proc.returncode == 2 and "Traceback" not in err, f"{exe} {args}: {err}"
        assert len(err.splitlines()) == 1, f"{exe} {args}: {err}"
        for w in words:
            assert w in err, f"{exe} {args}: {w!r} not in {err!r}"
    proc = node("plant", "-p", "bad")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and \
        len(proc.stderr.strip().splitlines()) == 1, proc.stderr


def test_write_and_load_round_trip_with_lists(tmp_path):
    from tslip_vp.config import load_scenario, write_scenario
    from tslip_vp.core.terrain import Terrain
    base = load_scenario(DEFAULT)
    sc = dataclasses.replace(base, n_steps=5,
                             terrain=Terrain(kind="sequence", heights=(0.0, -0.05, -0.1)),
                             controller=dataclasses.replace(base.controller,
                                                            leg_damping_offset=(900.0, 0.0, 5.0)))
    assert load_scenario(write_scenario(sc, tmp_path / "s.yaml")) == sc
    # "no heights" is written out as [] (rcl: unset), so a file never inherits a list
    sc2 = dataclasses.replace(sc, terrain=Terrain())
    p2 = write_scenario(sc2, tmp_path / "s2.yaml")
    assert "heights: []" in p2.read_text() and load_scenario(p2) == sc2
