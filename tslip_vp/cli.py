"""Command line of tslip_vp: ./tslip-vp COMMAND (see --help)."""
from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path



def _load(path, namespace: str = ""):
    """A scenario file (an overlay on the default scenario); exit 2 with one line if unusable."""
    from .config import ConfigError, default_scenario_path, load_scenario
    try:
        return load_scenario(path or default_scenario_path(), namespace)
    except ConfigError as e:
        print(f"tslip-vp: {e}", file=sys.stderr)
        raise SystemExit(2)




def _on_schedule(args, sc, command: str):
    """sc on the gain schedule of --schedule (a note if the file has gains of its own), or
    sc; None after one line on stderr (exit 2) for a schedule that cannot serve it."""
    if args.schedule is None:
        return sc
    from .config import default_scenario_path, read_yaml, section
    from .gait import schedule as S
    path = Path(args.scenario or default_scenario_path())
    try:
        out = S.on_schedule(sc, S.load_schedule(args.schedule))
    except S.ScheduleError as e:
        print(f"tslip-vp {command}: --schedule: {e}", file=sys.stderr)
        return None
    doc = read_yaml(path) or {}
    # the gains the file sets that the schedule's differ from (config/default.yaml: none)
    own = sorted(k for k in set(section(doc, "controller")) & set(S.LAW_GAINS + S.FUNCTIONS)
                 if getattr(sc.controller, k) != getattr(out.controller, k))
    if own:
        what = (f"a per-case gain file (gains tuned for that case)" if "tuning" in doc
                else "a scenario with gains of its own")
        print(f"tslip-vp {command}: note: {path} is {what}; --schedule replaces its "
              f"{len(own)} gains ({', '.join(own[:3])}{', ...' if len(own) > 3 else ''}) with "
              f"the schedule's at {sc.controller.xdot_des:g} m/s ({args.schedule})",
              file=sys.stderr)
    return out


def _add_schedule_option(p):
    p.add_argument("--schedule", nargs="?", metavar="FILE",
                   const=str(Path(__file__).resolve().parent.parent / "config" / "schedule.yaml"),
                   help="run on a gain schedule (default config/schedule.yaml): its gains at the "
                   "scenario's target speed on that speed's level gait replace the file's "
                   "(config/default.yaml is already the shipped schedule's run)")


def _cmd_simulate(args) -> int:
    """In-process run of a scenario; prints the per-step table as the steps complete."""
    import dataclasses
    from .analysis.table import print_table, write_csv
    from .core.engine import Engine
    sc = _on_schedule(args, _load(args.scenario), "simulate")
    if sc is None:
        return 2
    if args.steps:
        sc = dataclasses.replace(sc, n_steps=args.steps)
    if args.mode:
        sc = dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, mode=args.mode))
    eng = Engine(sc)
    results = print_table(eng.steps(), sys.stdout, every=args.every)
    s = eng.summary
    print(f"\n{s.status}{': ' + s.reason if s.reason else ''} after {s.steps} steps, "
          f"{s.sim_time:.3f} s simulated ({sc.sim.mode} mode)")
    if args.csv:
        write_csv(results, args.csv)
        print(f"per-step table written to {args.csv}")
    return 0 if s.status == "completed" else 1


def _cmd_run(args) -> int:
    """DDS bringup of a scenario (default config/default.yaml): tslip_vp.bringup. With
    --schedule the nodes load the scenario on the schedule, written to a file of its own
    (what simulate --schedule runs, so the two runs are the same, bit for bit)."""
    import tempfile
    from .bringup import run_args
    if args.schedule is None:
        return run_args(args)
    from .config import write_scenario
    from .ros.launch import normalize_namespace
    sc = _on_schedule(args, _load(args.scenario, normalize_namespace(args.namespace)), "run")
    if sc is None:
        return 2
    with tempfile.TemporaryDirectory(prefix="tslip_vp_schedule_") as tmp:
        name = Path(args.scenario or "default.yaml").stem
        args.scenario = str(write_scenario(sc, Path(tmp) / f"{name}.schedule.yaml", header=(
            f"# {name} on the gain schedule {args.schedule} (./tslip-vp run --schedule)\n")))
        return run_args(args)


def _add_bag_commands(sub):
    """`report`, `bag info`, `bag repair` (tslip_vp/analysis/report.py)."""
    from .analysis.report import add_commands
    add_commands(sub)


def _select_cases(names):
    from .gait.cases import all_cases, case_by_name, downhill_cases, step_down_cases
    groups = {"all": all_cases, "step_down": step_down_cases, "downhill": downhill_cases}
    out = []
    for n in names or ["all"]:
        out += groups[n]() if n in groups else [case_by_name(n)]
    return out


def _cmd_gaits(args) -> int:
    """Solve the gait library (level and downhill fixed points) into config/gaits.yaml."""
    from .gait.library import GAITS_FILE, compute_library, save_library
    lib = compute_library(progress=lambda m: print(m, flush=True))
    save_library(lib, args.out or GAITS_FILE, header=(
        "# Gaits the paper's cases start from (tslip_vp.gait.library; ./tslip-vp gaits rewrites it).\n"
        "# Level: duty factor on the paper's level line, damper dissipating 10 % of the spring energy.\n"
        "# Downhill (VP_B): the level gait's mean trunk pitch, duty factor as close below the target\n"
        "# as a periodic gait with stance ending by 98 % of the step allows.\n"))
    print(f"written {args.out or GAITS_FILE}")
    return 0


def _cmd_tune(args) -> int:
    """Tune the gains of the paper's cases with CMA-ES; writes config/cases/<case>.yaml."""
    import time
    from .gait.tuner import tune
    try:
        cases = _select_cases(args.cases)
    except KeyError as e:
        print(f"tslip-vp tune: {e.args[0]}", file=sys.stderr)
        return 2
    t0 = time.time()
    print(f"tuning {len(cases)} cases (seed {args.seed}, at most {args.generations} generations "
          f"of {args.popsize}); checkpoints in runs/tune/", flush=True)
    results = tune(cases, seed=args.seed, generations=args.generations, popsize=args.popsize,
                   workers=args.workers, scheduler=args.scheduler)
    ok = sum(r["recovered"] for r in results)
    print(f"\n{ok}/{len(results)} cases recovered; tuner wall time {time.time() - t0:.0f} s")
    for r in results:
        if r.get("skipped"):
            print(f"  {r['case']:24s} skipped: {r['skipped']}")
            continue
        print(f"  {r['case']:24s} {'recovered' if r['recovered'] else 'NOT recovered':14s} "
              f"steps {r['steps_to_recover']:4d}  cost {r['cost']:9.3f}  rho {r['rho']:.3f}  "
              f"{r['wall_s']:6.0f} s")
    return 0 if ok == len(results) else 1


def _cmd_reproduce(args) -> int:
    """Run the 32 step-down and 16 downhill cases from config/cases and with the gain
    schedule, table + figures."""
    import os
    import time
    t0 = time.time()
    figures = None
    if not args.no_figures and (args.scheduler or (args.workers or os.cpu_count() or 1) > 1):
        # the figures' processes, forked before this one loads the kernel: they import
        # matplotlib meanwhile (once: the second is forked from the first) and draw while
        # the runs go on (two: no figure waits for another)
        from .gait.parallel import Background
        figures = Background(_figure_process, processes=2)
    try:
        return _reproduce(args, t0, figures)
    finally:
        if figures is not None:
            figures.close()


def _figure_process():
    from .analysis.paper_figures import warm_up
    warm_up()


@contextlib.contextmanager
def _not_importable(*names):
    """Imports of these modules fail inside (as if not installed), unless loaded already."""
    blocked = [n for n in names if n not in sys.modules]
    sys.modules.update(dict.fromkeys(blocked))
    try:
        yield
    finally:
        for n in blocked:
            if sys.modules.get(n, 0) is None:
                del sys.modules[n]


# What numba imports only to offer what the kernel does not use: `coverage` (to report the
# compiled lines to a running coverage measurement) and, at its first load of compiled code,
# scipy.linalg (to find a BLAS for np.dot & co): 0.1-0.3 s of the run's serial start
_UNUSED_BY_THE_KERNEL = ("coverage", "scipy.linalg.cython_blas")


def _reproduce(args, t0, figures) -> int:
    import time
    with _not_importable(*_UNUSED_BY_THE_KERNEL):
        from .gait.sweep import reproduce
    try:
        names = [c.name for c in _select_cases(args.cases)]
    except KeyError as e:
        print(f"tslip-vp reproduce: {e.args[0]}", file=sys.stderr)
        return 2
    schedule = None if args.no_schedule else args.schedule
    if schedule is not None:
        from .gait.schedule import ScheduleError, shipped
        try:
            shipped(schedule)            # a file that is no schedule: one line, before any run
        except ScheduleError as e:
            print(f"tslip-vp reproduce: --schedule: {e}", file=sys.stderr)
            return 2
    from .gait.cases import case_by_name
    from .gait.parallel import Workers, progress_lines
    from .gait.sweep import PAPER, row_of
    say = lambda m: print(m, flush=True)
    out = Path(args.out)
    drawn, started = [], set()

    def draw(runs):
        """The figures whose case files' runs are done (drawn while the others run)."""
        from .analysis.paper_figures import draw, figure_cases, figure_jobs
        ready = [j for j, cases in enumerate(figure_cases(names))
                 if j not in started and all(n in runs for n in cases)]
        if not ready:
            return
        rows = [row_of(case_by_name(n), runs[n]) for n in names if n in runs]
        jobs = figure_jobs(rows, runs, out, PAPER)
        # without that process (one worker): drawn here, now
        where = figures if figures is not None else Workers(1)
        for j in ready:
            started.add(j)
            drawn.append(where.submit(draw, jobs[j]))
    compare_all = sorted(names) == sorted(c.name for c in _select_cases(["all"]))
    # one pool for the runs (forked with the kernel loaded); with the comparison, every
    # case's details are made in the sweep (a downhill case runs once: its details are its run)
    with _not_importable(*_UNUSED_BY_THE_KERNEL):
        from .core.batch import warm_up
        warm_up()                  # the kernel loaded (the pool's workers fork with it)
    with Workers(args.workers, args.scheduler) as pool:
        rows, runs = reproduce(out, names, progress=say, pool=pool, schedule=schedule,
                               details=compare_all, compare=compare_all,
                               on_runs=None if args.no_figures else draw)
    if compare_all:
        from .gait.comparison import compare, run_details, write_comparison
        details = run_details(names, progress=say, runs=runs, workers=1)
        for p in write_comparison(compare(details), out):
            print(f"written {p}")
    figure_done = progress_lines(say, len(drawn), "figure")
    for f in drawn:
        figure_done(f.result())
    ok = sum(bool(r.get("recovered")) for r in rows)
    flagged = [r for r in rows if r.get("flags")]
    print(f"\n{ok}/{len(rows)} cases recovered or periodic with their own gains "
          f"(config/cases); {len(flagged)} rows flagged against the paper's ranges; "
          f"{time.time() - t0:.1f} s")
    for r in flagged:
        print(f"  {r['case']:24s} {r['flags']}")
    if schedule is not None:
        own = [r for r in rows if r.get("needs_own_gains")]
        print(f"{sum(bool(r.get('schedule_recovered')) for r in rows)}/{len(rows)} recovered or "
              f"periodic with the gain schedule ({schedule}); {len(own)} still need their own "
              f"gains (needs_own_gains in the table)")
        for r in rows:
            if not r.get("schedule_recovered"):
                print(f"  {r['case']:24s} schedule: {r.get('schedule_status')}"
                      + ("; recovered with its own gains" if r.get("needs_own_gains") else ""))
    print(f"table: {Path(args.out) / 'reproduction_table.md'} (and .csv); figures in {args.out}")
    return 0 if ok == len(rows) else 1


def _numbers(kind):
    """An argparse type: '1,5,10', '1-30' or '5-45:5' (inclusive ranges) -> a tuple."""
    def parse(text):
        out = []
        try:
            for part in text.split(","):
                if "-" not in part[1:]:           # a number (maybe negative)
                    out.append(kind(part))
                    continue
                span, _, step = part.partition(":")
                i = span.index("-", 1)
                a, b, st = kind(span[:i]), kind(span[i + 1:]), kind(step or 1)
                out += [kind(round(a + k * st, 9)) for k in range(int(round((b - a) / st)) + 1)]
        except (ValueError, ZeroDivisionError):
            raise argparse.ArgumentTypeError(f"{text!r} is not a list like 1,5,10 or 1-30 or 5-45:5")
        return tuple(out)
    return parse


def _cmd_robustness(args) -> int:
    """The robustness benchmark (tslip_vp/gait/robustness.py): table, summary, figures."""
    import dataclasses
    from .gait import robustness as R
    out = Path(args.out)
    if args.scenario_of is not None:
        from .config import write_scenario
        try:
            sc, row = R.row_scenario(out, args.scenario_of)
        except (OSError, IndexError, KeyError) as e:
            print(f"tslip-vp robustness: {e}", file=sys.stderr)
            return 2
        path = Path(args.write or out / f"robustness_row_{args.scenario_of}.yaml")
        write_scenario(sc, path, header=(
            f"# row {args.scenario_of} of {out / R.TABLE}: {row['vp']} {row['speed']:g} m/s, "
            f"{row['kind']} {100 * row['drop']:g} cm at step {row['step']}"
            + (f", again {row['gap']} steps later" if row["gap"] else "")
            + (" (misperception not in the file)" if row["kind"] == "misperceived" else "")
            + f"; recovered: {row['recovered']}; gains {row['gains']}\n"))
        if row["kind"] == "misperceived":
            print("note: simulate perceives the drop exactly; the row's misperception is not in "
                  "the file", file=sys.stderr)
        print(f"written {path}: ./tslip-vp simulate {path}")
        return 0
    grid = R.QUICK if args.quick else R.Grid()
    cm = lambda v: None if v is None else tuple(round(x / 100.0, 6) for x in v)
    over = {"vps": args.vp and tuple(args.vp), "speeds": args.speeds, "drops": cm(args.drops),
            "steps": args.steps, "double_steps": args.double_steps, "gaps": args.gaps,
            "step_ups": cm(args.step_ups), "errors": cm(args.errors), "aux_steps": args.aux_steps,
            "seeds": args.seeds, "kinds": args.kinds and tuple(args.kinds),
            "ground_input": args.ground_input}
    try:
        grid = dataclasses.replace(grid, **{k: v for k, v in over.items() if v is not None})
    except ValueError as e:
        print(f"tslip-vp robustness: {e}", file=sys.stderr)
        return 2
    try:
        rows, meta = R.benchmark(out, grid, gains=args.gains or R.CASES_DIR, workers=args.workers,
                                 scheduler=args.scheduler, progress=lambda m: print(m, flush=True))
    except (FileNotFoundError, KeyError, R.ScheduleError) as e:
        print(f"tslip-vp robustness: {e}", file=sys.stderr)
        return 2
    if not args.no_figures:
        from .analysis.robustness_figures import all_figures
        all_figures(rows, out)
    print((out / R.SUMMARY).read_text())
    print(f"table {out / R.TABLE}, summary {out / R.SUMMARY}, figures robustness_*.png in {out}; "
          f"{meta['wall_s']:.0f} s")
    return 0


def _add_robustness_command(sub):
    # nothing heavy is imported here: every command builds this parser
    p = sub.add_parser("robustness", help="the robustness benchmark: drops at any step, double "
                       "drops, step-ups, misperceived drops, random terrain -> table + figures")
    p.add_argument("--out", default="results/robustness", help="output folder (default results/robustness)")
    p.add_argument("--gains", help="gain files: a scenario file or a folder of them, the nearest "
                   "by speed then drop height is used (default config/cases); or a gain "
                   "schedule file (its gains at each run's speed)")
    p.add_argument("--quick", action="store_true", help="a small grid (a few hundred runs)")
    p.add_argument("--vp", nargs="+", choices=["vp_a", "vp_b"])
    p.add_argument("--kinds", nargs="+", metavar="KIND",
                   help="single double step_up misperceived random (default all)")
    p.add_argument("--speeds", type=_numbers(float), help="m/s, e.g. 2,3.5,5")
    p.add_argument("--drops", type=_numbers(int), help="cm, e.g. 5-45:5")
    p.add_argument("--steps", type=_numbers(int), help="apex of a single drop, e.g. 1-30")
    p.add_argument("--double-steps", type=_numbers(int), help="apex of a double drop's first")
    p.add_argument("--gaps", type=_numbers(int), help="steps between a double drop's two")
    p.add_argument("--step-ups", type=_numbers(int), help="cm, e.g. 1-10")
    p.add_argument("--errors", type=_numbers(int), help="cm, perceived minus true drop, e.g. -5,-2,2,5")
    p.add_argument("--aux-steps", type=_numbers(int), help="apex of step-ups and misperceived drops")
    p.add_argument("--seeds", type=int, help="random terrain sequences per VP type and speed")
    p.add_argument("--ground-input", choices=["apex", "touchdown", "none"],
                   help="the controller's ground: apex (perceived, default), touchdown (the "
                   "foot height at touch-down, a drop seen one step late) or none; the last "
                   "two run a plant that reports no ground (unperceived drops)")
    p.add_argument("--workers", type=int, help="local processes (default: one per core)")
    p.add_argument("--scheduler", help="address of a Dask scheduler to run on instead")
    p.add_argument("--no-figures", action="store_true")
    p.add_argument("--scenario-of", type=int, metavar="ROW",
                   help="write the scenario of row ROW of the table in --out (for ./tslip-vp "
                   "simulate) and exit")
    p.add_argument("--write", metavar="FILE", help="with --scenario-of: the file to write")
    p.set_defaults(func=_cmd_robustness)


def _write_report(out, name: str, rows, meta: dict, md: str, say, t0: float):
    """<out>/<name>.json (meta and rows) and <name>.md, the table printed."""
    import json
    import time
    (out / f"{name}.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    (out / f"{name}.md").write_text(md)
    print(md)
    say(f"written {out / (name + '.md')} (and .json); {time.time() - t0:.0f} s")


def _cmd_schedule(args) -> int:
    """The gain schedule (tslip_vp/gait/schedule.py): tune, validate, write a scenario."""
    import time
    from pathlib import Path
    from .gait import schedule as S
    t0 = time.time()
    say = lambda m: print(m, flush=True)
    try:
        if args.action == "tune":
            from .gait import schedule_tune as T
            from .gait.distribution import Distribution
            dist = Distribution()
            if args.terrains:
                if len(args.terrains) != 3 or min(args.terrains) < 0:
                    print("tslip-vp schedule: --terrains takes three counts >= 0 (single, "
                          "double, downhill)", file=sys.stderr)
                    return 2
                dist = Distribution(counts=tuple(zip(("single", "double", "downhill"),
                                                     args.terrains)))
            sched = T.tune(vps=tuple(args.vp), speeds=args.speeds or T.SPEEDS, seed=args.seed,
                           generations=args.generations, popsize=args.popsize, dist=dist,
                           workers=args.workers, scheduler=args.scheduler,
                           out=Path(args.schedule), runs_dir=Path(args.runs), progress=say)
            for row in sched.tuning["per_speed"]:
                say(f"  {row['vp']} {row['speed']:g} m/s: {row['recovered']}/{row['n']} training "
                    f"terrains recovered, {row['fell']} fell, cost {row['start_cost']:.1f} -> "
                    f"{row['cost']:.1f} in {row['generations']} generations, {row['wall_s']:.0f} s")
            say(f"written {args.schedule}; {time.time() - t0:.0f} s")
            return 0
        if args.action == "design":
            from .gait import schedule_design as SD
            for vp in args.vp:
                try:
                    SD.recipe(vp, args.slope)
                except ValueError as e:
                    print(f"tslip-vp schedule design: {e}", file=sys.stderr)
                    return 2
            for vp in args.vp:
                SD.design_schedule(vp, speeds=args.speeds or (2.0, 3.0, 4.0, 5.0), seed=args.seed,
                                   slope=args.slope, out=Path(args.schedule),
                                   runs_dir=Path(args.runs), generations=args.generations,
                                   popsize=args.popsize, workers=args.workers or 2,
                                   progress=say)
                if vp == "vp_b" and SD.recipe(vp, args.slope)[1] == "consecutive":
                    # the slope laws act on the designed sets' drop laws: tuned after them
                    from .gait import slope_design as SL
                    SL.design_slope_laws(args.schedule, vp, workers=args.workers or 2,
                                         progress=say)
            say(f"written {args.schedule}; {time.time() - t0:.0f} s")
            return 0
        if args.action == "slope":
            from .gait import slope_design as SL
            from .gait.robustness import _shown
            for vp in args.vp:
                if vp != "vp_b":
                    print(f"tslip-vp schedule slope: {vp} has no slope laws (the paper runs "
                          "downhill with VP_B only)", file=sys.stderr)
                    return 2
            if not args.judge_only:
                SL.design_slope_laws(args.schedule, "vp_b", generations=args.generations,
                                     workers=args.workers or 1, scheduler=args.scheduler,
                                     seed=args.seed, runs_dir=Path(args.runs), progress=say)
                say(f"written {args.schedule}; {time.time() - t0:.0f} s")
            t1 = time.time()
            rows = SL.judge(S.load_schedule(args.schedule), workers=args.workers or 1,
                            scheduler=args.scheduler)
            out = Path(args.out)
            out.mkdir(parents=True, exist_ok=True)
            meta = {"schedule": _shown(args.schedule), "wall_s": time.time() - t1,
                    "workers": args.scheduler or f"{args.workers or 1} local processes",
                    "what": "Recovered: the criteria of `reproduce` (from 50 steps after the "
                            "downhill's first apex, 500 steps within 1 % of the speed and 1 deg "
                            "of the mean pitch of the periodic downhill gait, which keeps the "
                            "level gait's)."}
            _write_report(out, "downhill", rows, meta, SL.judgement_markdown(rows, meta), say, t0)
            return 0
        if args.action == "validate":
            from .gait import schedule_tune as T
            from .gait.cases import HOLD_FOR, RECOVER_WITHIN
            rows = T.validate(args.schedule, vps=tuple(args.vp), workers=args.workers,
                              scheduler=args.scheduler, progress=say)
            out = Path(args.out)
            out.mkdir(parents=True, exist_ok=True)
            from .gait.robustness import _shown
            meta = {"schedule": _shown(args.schedule), "wall_s": time.time() - t0,
                    "workers": args.scheduler or f"{args.workers or __import__('os').cpu_count()}"
                    " local processes", "hold": HOLD_FOR, "recover_within": RECOVER_WITHIN}
            _write_report(out, "validation", rows, meta, T.validation_markdown(rows, meta), say, t0)
            return 0
        if args.action == "default":
            from .config import default_scenario, default_scenario_path, write_scenario
            sc = default_scenario()
            new = S.on_schedule(sc, S.load_schedule(args.schedule))
            path = default_scenario_path()
            v, vp = sc.controller.xdot_des, sc.controller.vp_type
            write_scenario(new, path, header=DEFAULT_HEADER.format(
                vp=vp.upper(), speed=v, drop=-100 * new.terrain.step_height, i=new.terrain.i_sd,
                n=new.n_steps, schedule=Path(args.schedule).name))
            say(f"written {path}: {vp} at {v:g} m/s on the schedule {args.schedule} "
                + ("(unchanged)" if new == sc else "(its gains changed)"))
            return 0
        # scenario
        from .config import write_scenario
        from .core.terrain import Terrain
        from .gait.cases import HOLD_FOR, RECOVER_WITHIN
        if args.downhill is not None:
            terrain = Terrain(kind="downhill", drop_per_step=-args.downhill / 100.0,
                              i_start=args.step)
        elif args.drop:
            terrain = Terrain(kind="step_down", step_height=-args.drop / 100.0, i_sd=args.step)
        else:
            terrain = Terrain()
        n = args.steps or args.step + RECOVER_WITHIN + HOLD_FOR
        if terrain.kind != "level" and n <= args.step:
            raise S.ScheduleError(f"--steps {n}: the run ends before its {terrain.kind} at "
                                  f"apex {args.step}")
        sc = S.scenario(args.vp[0], args.speed, terrain, n, S.load_schedule(args.schedule))
        path = write_scenario(sc, args.write, header=(
            f"# {args.vp[0].upper()} at {args.speed:g} m/s, {terrain.kind}; gains: the schedule "
            f"{args.schedule} at {args.speed:g} m/s (written by ./tslip-vp schedule scenario)\n"))
        say(f"written {path}: ./tslip-vp simulate {path}  (over DDS: ./tslip-vp run {path})")
        return 0
    except S.ScheduleError as e:
        print(f"tslip-vp schedule: {e}", file=sys.stderr)
        return 2


DEFAULT_HEADER = """\
# Default scenario (the main job): {vp} at {speed:g} m/s over a {drop:g} cm step-down at step {i}
# (only the plant's terrain knows where: the controller perceives the drop in the APEX event);
# {n} steps. The controller is the gain schedule's ({schedule}: one gain set per VP type and
# speed for every drop) on the level gait of config/gaits.yaml: written by
# `./tslip-vp schedule default`; rerun it after a change of the schedule (a test says so).
# Every scenario file is an overlay on this one. Gains tuned for one case are the exception:
# config/cases/<case>.yaml.
"""


def _add_schedule_command(sub):
    # nothing heavy is imported here: every command builds this parser
    from pathlib import Path
    from .rclyaml import nonneg_int, positive_int
    root = Path(__file__).resolve().parent.parent
    p = sub.add_parser("schedule", help="the gain schedule: tune it over terrain distributions, "
                       "validate it on held-out terrains, write a scenario for any speed")
    act = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    for name, text in (("tune", "tune config/schedule.yaml (CMA-ES per VP type and speed over "
                        "random drops, double drops, downhill; resumes from runs/schedule/)"),
                       ("design", "design the VP types' sections of config/schedule.yaml from "
                        "the physics (gait/schedule_design.py): deadbeat drop-step offsets and "
                        "damping solved per drop on the engine, VP_B's slope laws from the "
                        "downhill gaits, the laws chosen (VP_A: and CMA-tuned) on the training "
                        "draw; resumes from runs/schedule_design/"),
                       ("slope", "tune VP_B's slope laws in config/schedule.yaml (slope gains, "
                        "damping and touch-down-angle scales; CMA-ES on training downhill runs, "
                        "the rest of the sets kept) and judge them on the paper's downhill cases "
                        "-> results/schedule/downhill/"),
                       ("validate", "the schedule on its training terrains and on held-out ones "
                        "-> results/schedule/validation.md"),
                       ("scenario", "write a scenario at any speed in the schedule's range"),
                       ("default", "rewrite config/default.yaml's controller from the schedule "
                        "(its VP type and speed; run it after every change of the schedule)")):
        q = act.add_parser(name, help=text)
        q.add_argument("--schedule", default=str(root / "config" / "schedule.yaml"),
                       help="the schedule file (default config/schedule.yaml)")
        q.add_argument("--vp", nargs="+", choices=["vp_a", "vp_b"], default=["vp_a", "vp_b"])
        if name not in ("scenario", "default"):
            q.add_argument("--workers", type=int, help="local processes (default: one per core)")
            q.add_argument("--scheduler", help="address of a Dask scheduler to run on instead")
    q = act.choices["tune"]
    q.add_argument("--speeds", type=_numbers(float), help="m/s (default 2,3,4,5)")
    q.add_argument("--seed", type=int, default=1)
    q.add_argument("--generations", type=int, default=40)
    q.add_argument("--popsize", type=int, default=12)
    q.add_argument("--terrains", type=_numbers(int), metavar="S,D,H",
                   help="training terrains per speed: single drops, double drops, downhill "
                   "runs (default 12,4,4; VP_A draws no downhill)")
    q.add_argument("--runs", default=str(root / "runs" / "schedule"),
                   help="checkpoints and finished speeds (default runs/schedule; delete to start over)")
    q = act.choices["design"]
    q.add_argument("--speeds", type=_numbers(float), help="m/s (default 2,3,4,5)")
    q.add_argument("--seed", type=int, default=1, help="of the training draw (default 1)")
    q.add_argument("--slope", choices=["consecutive", "mean", "off"],
                   help="the slope laws: consecutive (VP_B's default: damping and touch-down "
                   "angle of the downhill gaits on the consecutive-change slope estimate), mean "
                   "(the damping on the mean of the perceived changes), off (VP_A's only mode: "
                   "none; a drop's step still gets its deadbeat damping)")
    q.add_argument("--generations", type=int, help="CMA-ES generations over the law gains per "
                   "speed after the best case file's (default: VP_A 12, VP_B 0)")
    q.add_argument("--popsize", type=int, help="CMA-ES population (default 8)")
    q.add_argument("--runs", default=str(root / "runs" / "schedule_design"),
                   help="finished speeds (default runs/schedule_design; delete to start over)")
    q = act.choices["slope"]
    q.set_defaults(vp=["vp_b"])
    q.add_argument("--generations", type=int, default=30)
    q.add_argument("--seed", type=int, default=1, help="of the CMA-ES search (default 1)")
    q.add_argument("--judge-only", action="store_true", help="only judge the file's slope laws")
    q.add_argument("--runs", default=str(root / "runs" / "slope_design"),
                   help="finished speeds (default runs/slope_design; delete to start over)")
    q.add_argument("--out", default="results/schedule/downhill",
                   help="output folder (default results/schedule/downhill)")
    act.choices["validate"].add_argument("--out", default="results/schedule",
                                         help="output folder (default results/schedule)")
    q = act.choices["scenario"]
    q.add_argument("--speed", type=float, required=True, help="m/s")
    q.add_argument("--drop", type=float, help="a single drop of this many cm at --step")
    q.add_argument("--downhill", type=float, help="cm per step from --step on")
    q.add_argument("--step", type=nonneg_int, default=3, help="apex of the (first) drop (default 3)")
    q.add_argument("--steps", type=positive_int, help="n_steps (default: the drop's step + 550)")
    q.add_argument("--write", required=True, metavar="FILE")
    p.set_defaults(func=_cmd_schedule)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="tslip-vp",
                                     description="TSLIP + virtual point running biped simulation.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    from .rclyaml import positive_int

    p = sub.add_parser("simulate", help="run a scenario in-process and print the per-step table")
    p.add_argument("scenario", nargs="?", default=None,
                   help="scenario parameter file, an overlay on the default scenario "
                   "(default: config/default.yaml)")
    p.add_argument("--steps", type=positive_int, help="override n_steps")
    p.add_argument("--mode", choices=["sampled", "continuous"], help="override the hip-law mode")
    p.add_argument("--every", type=positive_int, default=1, help="print every n-th step")
    p.add_argument("--csv", help="also write the per-step table to this CSV file")
    _add_schedule_option(p)
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("run", help="the main job: run a scenario over DDS (plant and controller "
                       "nodes as separate processes), print the per-step table")
    from .bringup import add_arguments
    add_arguments(p)
    _add_schedule_option(p)
    p.set_defaults(func=_cmd_run)

    _add_bag_commands(sub)

    p = sub.add_parser("gaits", help="solve the gait library into config/gaits.yaml")
    p.add_argument("--out", help="write here instead of config/gaits.yaml")
    p.set_defaults(func=_cmd_gaits)

    p = sub.add_parser("tune", help="tune the cases' gains (CMA-ES), write config/cases/")
    p.add_argument("cases", nargs="*", help="case names, or all | step_down | downhill (default all)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--generations", type=int, default=40)
    p.add_argument("--popsize", type=int, default=12)
    p.add_argument("--workers", type=int, help="local processes (default: one per core)")
    p.add_argument("--scheduler", help="address of a Dask scheduler to run on instead")
    p.set_defaults(func=_cmd_tune)

    p = sub.add_parser("reproduce", help="run the paper's sweeps with the case files (config/cases) "
                       "and with the gain schedule: table + figures")
    p.add_argument("cases", nargs="*", help="case names, or all | step_down | downhill (default all)")
    p.add_argument("--out", default="results", help="output folder (default results/)")
    p.add_argument("--schedule", default=str(Path(__file__).resolve().parent.parent / "config"
                                             / "schedule.yaml"),
                   help="the gain schedule run beside the case files (default config/schedule.yaml)")
    p.add_argument("--no-schedule", action="store_true",
                   help="the case files only (the table's schedule columns stay empty)")
    p.add_argument("--workers", type=int, help="local processes (default: one per core)")
    p.add_argument("--scheduler", help="address of a Dask scheduler to run on instead")
    p.add_argument("--no-figures", action="store_true")
    p.set_defaults(func=_cmd_reproduce)

    _add_robustness_command(sub)
    _add_schedule_command(sub)

    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    try:
        return args.func(args)
    except Exception as e:
        # an argument no parameter may take, a speed no gait exists at: one line, no traceback
        from .core.params import ParameterError
        from .gait.fixed_point import NoGait
        if not isinstance(e, (ParameterError, NoGait)):
            raise
        print(f"tslip-vp {args.command}: {e}", file=sys.stderr)
        return 2


def bringup_main(argv=None) -> int:
    """`ros2 run tslip_vp bringup ARGS` is `./tslip-vp run ARGS` (one parser, --schedule too);
    the --ros-args that `ros2 run` may pass are ignored."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--ros-args" in argv:
        argv = argv[:argv.index("--ros-args")]
    return main(["run", *argv])


if __name__ == "__main__":
    sys.exit(main())
