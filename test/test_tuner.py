"""The tuner: seeded CMA-ES per case that resumes as if never stopped, data-only checkpoints,
chains of cases, the linear design it starts from, the case files it writes (with their
provenance), and the same result on a process pool, after a kill and on Dask."""
import json
import os
import signal
import subprocess
import sys
import time
from importlib import metadata

import numpy as np
import pytest
import yaml

from tslip_vp.config import load_scenario, section
from tslip_vp.gait import tuner as T
from tslip_vp.gait.cases import case_by_name, scenario_for, score, target_record
from tslip_vp.gait.library import load_library
from tslip_vp.gait.tuner import CaseTuner, CheckpointError

LIB = load_library()


class Interrupted(Exception):
    """Stands for a kill: raised from inside the objective, mid-generation."""


def counting_tuner(case, seed, generations, popsize=4, stop_at=None):
    """A CaseTuner whose objective counts its calls and raises Interrupted at call stop_at."""
    t = CaseTuner(case, LIB, seed=seed, generations=generations, popsize=popsize,
                  log=lambda m: None)
    t.calls = 0
    objective = t.objective

    def counted(u):
        t.calls += 1
        if t.calls == stop_at:
            raise Interrupted
        return objective(u)
    t.objective = counted
    return t


def test_tuner_resumes_to_the_requested_generations_as_if_never_interrupted(tmp_path):
    case = case_by_name("sd_vp_b_5ms_10cm")
    full = counting_tuner(case, 7, generations=4)
    want = full.run(tmp_path / "full.json")
    assert full.calls == 16 and want["generations"] == 4 and len(want["history"]) == 4
    ck = tmp_path / "ck.json"
    # a run asked for 1 generation, resumed asking for 4 (the tuner's CLI rerun with more)
    counting_tuner(case, 7, generations=1).run(ck)
    # ... and that one interrupted in its third generation, at its third evaluation
    t = counting_tuner(case, 7, generations=4, stop_at=4 + 3)
    with pytest.raises(Interrupted):
        t.run(ck)
    assert len(json.loads(ck.read_text())["generations"]) == 2     # gens 1 and 2 kept
    last = counting_tuner(case, 7, generations=4)
    got = last.run(ck)
    assert last.calls == 2 * 4            # only generations 3 and 4 evaluated again
    assert got == want                    # gains, cost, history, generations, evaluations
    assert json.loads(ck.read_text()) == json.loads((tmp_path / "full.json").read_text())
    # a resume asking for fewer generations is the shorter run, replayed without evaluating
    short = counting_tuner(case, 7, generations=2)
    two = counting_tuner(case, 7, generations=2).run(tmp_path / "two.json")
    assert short.run(ck) == two and short.calls == 0
    assert two["history"] == want["history"][:2]
    other = counting_tuner(case, 8, generations=1).run(tmp_path / "other.json")
    assert other["history"][0] != want["history"][0]       # the seed matters


def test_tuner_checkpoint_is_data_a_planted_file_runs_nothing(tmp_path):
    import pickle
    case = case_by_name("sd_vp_b_5ms_10cm")
    marker = tmp_path / "code_ran"

    class Payload:
        def __reduce__(self):
            return (marker.touch, ())
    planted = pickle.dumps({"es": Payload(), "gen": 0, "best": (0.0, []), "history": []})
    # the old checkpoint name next to the new one: never loaded, a log line says so
    (tmp_path / "a.pkl").write_bytes(planted)
    logs = []
    t = CaseTuner(case, LIB, seed=7, generations=1, popsize=4, log=logs.append)
    assert t.run(tmp_path / "a.json")["generations"] == 1
    assert not marker.exists()
    assert any("ignoring" in m and "a.pkl" in m for m in logs)
    # a pickle (or anything that is not the JSON checkpoint) at the checkpoint's own name:
    # refused with a sentence naming the file, nothing run
    bad_docs = [planted, b"", b"[1, 2]", b'{"format": "x"}',
                json.dumps(dict(t.header(), generations=[{"x": [[0.0]], "f": [1.0]}])).encode(),
                json.dumps(dict(t.header(), seed=8, generations=[])).encode(),
                json.dumps(dict(t.header(), popsize=5, generations=[])).encode()]
    for i, doc in enumerate(bad_docs):
        p = tmp_path / f"bad{i}.json"
        p.write_bytes(doc)
        with pytest.raises(CheckpointError, match=f"bad{i}.json: "):
            CaseTuner(case, LIB, seed=7, generations=1, popsize=4, log=logs.append).run(p)
        assert p.read_bytes() == doc and not marker.exists()    # left as it was, not run
    # a checkpoint whose populations do not replay (tampered, or another cma) is refused
    doc = json.loads((tmp_path / "a.json").read_text())
    doc["generations"][0]["x"][0][0] += 1e-9
    (tmp_path / "tampered.json").write_text(json.dumps(doc))
    with pytest.raises(CheckpointError, match="does not replay"):
        CaseTuner(case, LIB, seed=7, generations=2, popsize=4,
                  log=logs.append).run(tmp_path / "tampered.json")


def test_linear_design_is_a_seeded_stable_start_the_nonlinear_loop_confirms():
    """The start point: of a seeded sample of gain sets, one of the n_try with the smallest
    linearised spectral radius, the best of those by the objective; rho < 1, and the
    nonlinear closed loop, knocked 1 % off its speed on level ground, returns; a gain set
    of the same sample with rho > 1.2 does not."""
    import dataclasses
    from tslip_vp.core.engine import Engine
    from tslip_vp.core.terrain import Terrain
    case = case_by_name("sd_vp_a_3ms_10cm")
    t = CaseTuner(case, LIB, seed=3, log=lambda m: None)
    n_samples, n_try = 400, 8
    u = T.linear_design(t, n_samples=n_samples, n_try=n_try)
    assert np.array_equal(u, T.linear_design(t, n_samples=n_samples, n_try=n_try))
    sample = np.random.default_rng(3).normal(0.0, 2.0, (n_samples, len(t.names)))
    rhos = np.array([t.rho(t.gains(c)) for c in sample])
    i = int(np.flatnonzero((sample == u).all(axis=1))[0])          # drawn from the sample
    assert rhos[i] <= np.sort(rhos)[n_try - 1] and rhos[i] < 1.0
    assert t.objective(u) <= t.objective(sample[int(np.argmin(rhos))])
    other = CaseTuner(case, LIB, seed=4, log=lambda m: None)
    assert not np.array_equal(u, T.linear_design(other, n_samples=n_samples, n_try=n_try))

    def speed_error(gains):
        sc = scenario_for(case, LIB, gains, n_steps=80)
        sc = dataclasses.replace(sc, terrain=Terrain(), initial=dataclasses.replace(
            sc.initial, x_dot=1.01 * sc.initial.x_dot))
        res = Engine(sc).run()
        return len(res), [abs(r.apex_x_dot - case.speed) / case.speed for r in res]
    n, e = speed_error(t.gains(u))
    assert n == 80 and max(e[-10:]) < 0.01 * e[0]
    unstable = sample[int(np.flatnonzero(rhos > 1.2)[0])]
    n, e = speed_error(t.gains(unstable))
    assert n < 80 or max(e[-10:]) > e[0]


def test_start_point_takes_the_better_of_the_previous_case_and_a_linear_design(monkeypatch):
    case = case_by_name("dh_vp_b_5ms_20cm")
    t = CaseTuner(case, LIB, seed=5, log=lambda m: None)
    shipped = yaml.safe_load((T.CASES_DIR / f"{case.name}.yaml").read_text())
    tuned = {n: v for n, v in section(shipped, "controller").items() if n in t.names}
    assert set(tuned) == set(t.names)
    design = T.linear_design(t)
    monkeypatch.setattr(T, "linear_design", lambda tuner: design)      # computed once
    as_u = np.array([tuned[n] for n in t.names]) / t.scale
    assert np.array_equal(T.start_point(t, tuned), as_u)                # tuned beats random
    assert np.array_equal(T.start_point(t, None), design)
    worse = {n: 40 * v for n, v in tuned.items()}                        # falls at once
    assert t.objective(np.array([worse[n] for n in t.names]) / t.scale) > t.objective(design)
    assert np.array_equal(T.start_point(t, worse), design)


CHAIN = ["dh_vp_b_5ms_20cm", "dh_vp_b_5ms_10cm"]      # one chain, tuned 10 cm first
SEED, GENS, POP = 1, 2, 4


def _chain_files(d):
    """The case files written into d/cases, with the folder's own path taken out."""
    rel = os.path.relpath(d, T.ROOT)
    return {p.name: p.read_text().replace(rel, "<dir>")
            for p in sorted((d / "cases").glob("*.yaml"))}


def test_tuner_chain_on_dask_on_the_pool_killed_and_rerun_gives_one_result(
        tmp_path, dask_scheduler, monkeypatch, capsys):
    """A chain tuned on Dask, and the same chain on the process pool killed (SIGKILL) in
    the middle of its second case, then rerun: the same results and case files."""
    cases = [case_by_name(n) for n in CHAIN]
    kw = dict(seed=SEED, generations=GENS, popsize=POP)
    a, b = tmp_path / "dask", tmp_path / "killed"
    on_dask = T.tune(cases, scheduler=dask_scheduler, out_dir=str(a / "cases"),
                     runs_dir=str(a / "runs"), **kw)
    assert [r["case"] for r in on_dask] == ["dh_vp_b_5ms_10cm", "dh_vp_b_5ms_20cm"]
    # the same chain in a process of its own, killed once the second case has a checkpoint
    code = ("import sys; from tslip_vp.gait.cases import case_by_name; "
            "from tslip_vp.gait.tuner import tune; "
            f"tune([case_by_name(n) for n in {CHAIN!r}], {SEED}, {GENS}, {POP}, workers=1, "
            "out_dir=sys.argv[1] + '/cases', runs_dir=sys.argv[1] + '/runs')")
    ck = b / "runs" / "dh_vp_b_5ms_20cm.json"
    with open(tmp_path / "killed.log", "wb") as log:
        p = subprocess.Popen([sys.executable, "-c", code, str(b)], stdout=log,
                             stderr=subprocess.STDOUT, start_new_session=True)
        try:
            deadline = time.monotonic() + 240
            while not ck.exists():
                assert p.poll() is None, (tmp_path / "killed.log").read_text()
                assert time.monotonic() < deadline, "no checkpoint of the second case"
                time.sleep(0.01)
        finally:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    done = len(json.loads(ck.read_text())["generations"])
    assert 1 <= done < GENS, done                      # killed mid-case
    assert list(_chain_files(b)) == ["dh_vp_b_5ms_10cm.yaml"]
    # rerun (here, in this process): the resumed cases keep the starts they had
    starts, start_point = [], T.start_point
    monkeypatch.setattr(T, "start_point", lambda *a: starts.append(a) or start_point(*a))
    again = T.tune_chain(T.chains(cases)[0], SEED, GENS, POP, out_dir=str(b / "cases"),
                         runs_dir=str(b / "runs"))
    strip = lambda rs: [{k: v for k, v in r.items() if k != "wall_s"} for r in rs]
    assert strip(again) == strip(on_dask) and starts == []
    assert _chain_files(b) == _chain_files(a)
    assert f"dh_vp_b_5ms_20cm: resuming after generation {done}" in capsys.readouterr().out
    first, second = on_dask
    check_case_file(a / "cases" / "dh_vp_b_5ms_10cm.yaml", first)
    check_case_file(a / "cases" / "dh_vp_b_5ms_20cm.yaml", second)


def test_tuner_chain_starts_each_case_from_its_predecessor(tmp_path, monkeypatch):
    """tune_chain: a case starts from the better of the previous case's result and its own
    linear design. The linear design is replaced here, for the second case by no control
    at all (which falls at once), so the first case's gains must win."""
    cases = [case_by_name("dh_vp_b_5ms_10cm"), case_by_name("dh_vp_b_5ms_20cm")]
    shipped = yaml.safe_load((T.CASES_DIR / f"{cases[0].name}.yaml").read_text())
    tuned = section(shipped, "controller")

    def design(tuner, **kw):
        if tuner.case == cases[0]:
            return np.array([tuned[n] for n in tuner.names]) / tuner.scale
        return np.zeros(len(tuner.names))
    monkeypatch.setattr(T, "linear_design", design)
    first, second = T.tune_chain(cases, SEED, 1, POP, out_dir=str(tmp_path / "cases"),
                                 runs_dir=str(tmp_path / "runs"))
    assert first["recovered"]
    x0 = json.loads((tmp_path / "runs" / f"{cases[1].name}.json").read_text())["x0"]
    t = CaseTuner(cases[1], LIB, seed=0, log=lambda m: None)
    assert np.array_equal(x0, np.array([first["gains"][n] for n in t.names]) / t.scale)
    assert second["cost"] < t.objective(np.zeros(len(t.names)))


def check_case_file(path, result):
    """A written case file: the nodes' scenario of the tuned gains, and its provenance."""
    case = case_by_name(path.stem)
    assert load_scenario(path) == scenario_for(case, LIB, result["gains"])
    doc = yaml.safe_load(path.read_text())
    prov = doc["tuning"]["ros__parameters"]
    rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=T.ROOT, capture_output=True,
                         text=True, check=True).stdout.strip()
    assert prov["git_revision"] == rev
    for k in ("seed", "generations", "evaluations", "cost", "recovered", "steps_to_recover"):
        assert prov[k] == result[k], k
    assert prov["rho_linear"] == result["rho"] and prov["popsize"] == POP
    assert prov["max_generations"] == GENS and prov["objective"] == T.OBJECTIVE
    for dist in ("numpy", "numba", "scipy", "cma"):
        assert prov[dist] == metadata.version(dist), dist
    assert prov["gaits"] == "config/gaits.yaml"
    # what it claims is what the file does, as the nodes load it
    out = score(case, load_scenario(path), target_record(case, LIB), full=True)
    assert (out.recovered, out.steps_to_recover) == (prov["recovered"], prov["steps_to_recover"])
    assert path.read_text().startswith(f"# {path.stem}: downhill of")
