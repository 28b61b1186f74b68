"""Command line of tslip_vp: ./tslip-vp COMMAND (see --help)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

DEFAULT_SCENARIO = Path(__file__).resolve().parent.parent / "config" / "default.yaml"


def _load(path):
    from .config import ConfigError, load_scenario
    try:
        return load_scenario(path)
    except ConfigError as e:
        print(f"tslip-vp: {e}", file=sys.stderr)
        raise SystemExit(2)


def _cmd_simulate(args) -> int:
    """In-process run of a scenario; prints the per-step table as the steps complete."""
    import dataclasses
    from .analysis.table import print_table, write_csv
    from .core.engine import Engine
    sc = _load(args.scenario)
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
    """DDS bringup of a scenario (default config/default.yaml): tslip_vp.bringup."""
    from .bringup import run_args
    return run_args(args)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="tslip-vp",
                                     description="TSLIP + virtual point running biped simulation.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("simulate", help="run a scenario in-process and print the per-step table")
    p.add_argument("scenario", nargs="?", default=str(DEFAULT_SCENARIO),
                   help="scenario parameter file (default: config/default.yaml)")
    p.add_argument("--steps", type=int, help="override n_steps")
    p.add_argument("--mode", choices=["sampled", "continuous"], help="override the hip-law mode")
    p.add_argument("--every", type=int, default=1, help="print every n-th step")
    p.add_argument("--csv", help="also write the per-step table to this CSV file")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("run", help="the main job: run a scenario over DDS (plant and controller "
                       "nodes as separate processes), print the per-step table")
    from .bringup import add_arguments
    add_arguments(p)
    p.set_defaults(func=_cmd_run)

    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
