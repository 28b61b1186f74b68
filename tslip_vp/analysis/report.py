"""`tslip-vp report BAG` and `tslip-vp bag info|repair`: a recorded run for people.

report: the per-step table (printed and written as steps.csv), the PNG figures
and, on request, the GIF, into a folder next to the bag (`<bag>_report/`).
Every problem with the bag (missing, cut short, not MCAP, no simulation in it)
is a BagError with one sentence; the CLI prints it and exits non-zero.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

from ..bag import Bag, BagError, open_bag, repair


def default_report_dir(bag: Bag) -> Path:
    base = bag.directory if bag.directory is not None else bag.path.with_suffix("")
    return base.parent / f"{base.name}_report"


def make_report(bag_path, out_dir=None, gif: bool = False, namespace: Optional[str] = None,
                every: int = 1, out=None, gif_whole: bool = False,
                gif_speed: Optional[float] = None) -> dict:
    """Table, figures (and GIF) of the run in a bag. Returns {'csv', 'figures', 'gif', 'dir'}.

    The GIF covers the ground change ± a few steps (gif_whole: the whole run) at gif_speed
    seconds of simulation per second (default figures.GIF_SPEED, slow motion)."""
    out = sys.stdout if out is None else out
    from .bagtable import load_run
    from .figures import GIF_SPEED, write_figures, write_gif
    from .table import print_table, write_csv

    bag = open_bag(bag_path)
    if bag.recovered:
        out.write(f"note: {bag.report}\n")
    run = load_run(bag, namespace)
    out_dir = Path(out_dir) if out_dir else default_report_dir(bag)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise BagError(f"cannot create the report folder {out_dir}: {e.strerror}.") from None
    for note in run.notes:
        if note != bag.report:
            out.write(f"note: {note}\n")
    result = {"dir": out_dir, "csv": None, "figures": [], "gif": None}
    if run.steps:
        print_table(run.steps, out, every=every)
        result["csv"] = out_dir / "steps.csv"
        write_csv(run.steps, result["csv"])
    if run.status:
        st = run.status
        out.write(f"\n{st['status']}{': ' + st['reason'] if st['reason'] else ''} after "
                  f"{st['steps']} steps, {st['sim_time']:.3f} s simulated\n")
    result["figures"] = write_figures(run, out_dir)
    if gif:
        try:
            result["gif"] = write_gif(run, out_dir / "run.gif", whole=gif_whole,
                                      speed=GIF_SPEED if gif_speed is None else gif_speed)
        except ValueError as e:
            raise BagError(f"no run.gif of {bag.directory or bag.path}: {e}.") from None
    out.write(f"\nreport of {bag.directory or bag.path} ({run.namespace or '/'}) in {out_dir}:\n")
    for p in ([result["csv"]] if result["csv"] else []) + result["figures"] + (
            [result["gif"]] if result["gif"] else []):
        out.write(f"  {p.name}\n")
    out.flush()
    return result


def _qos_word(profiles) -> str:
    if not profiles:
        return "-"
    q = profiles[0]
    hist = q.get("history", "?")
    if hist == "keep_last":
        hist = f"keep_last({q.get('depth')})"
    words = [q.get("reliability", "?"), q.get("durability", "?")]
    if hist not in ("unknown", "?"):
        words.append(hist)
    more = f" (+{len(profiles) - 1})" if len(profiles) > 1 else ""
    return " ".join(words) + more


def bag_info(path) -> str:
    """A description of a bag: what the reader found, topics, time range, provenance."""
    bag = open_bag(path)
    size = bag.path.stat().st_size
    lines = [f"bag:        {bag.directory or bag.path}"
             + (f" (file {bag.path.name})" if bag.directory else ""),
             f"size:       {size / 1e6:.2f} MB, {bag.chunk_count} chunks",
             f"state:      {'RECOVERED: ' if bag.recovered else ''}{bag.report}"]
    if bag.start_ns is not None:
        lines.append(f"time:       {bag.start_ns / 1e9:.3f} to {bag.end_ns / 1e9:.3f} s "
                     f"(log time; simulation time for tslip_vp recordings)")
    lines.append(f"messages:   {bag.message_count}")
    width = max([len(t) for t in bag.topics] + [5])
    twidth = max([len(t.type) for t in bag.topics.values()] + [4])
    lines.append("topics:")
    for name in sorted(bag.topics):
        t = bag.topics[name]
        lines.append(f"  {name:<{width}}  {t.type:<{twidth}}  {t.count:>8}  {_qos_word(t.qos)}")
    p = bag.provenance or {}
    if p:
        bits = []
        if "version" in p:
            bits.append(f"{p.get('product', 'tslip_vp')} {p['version']}")
        if "git_revision" in p:
            bits.append(f"git {p['git_revision']}")
        if "created" in p:
            bits.append(f"recorded {p['created']}")
        if p.get("config_file"):
            bits.append(f"config {p['config_file']}")
        elif p.get("config"):
            bits.append("config stored")
        if isinstance(p.get("packages"), dict):
            bits.append(f"{len(p['packages'])} package versions")
        lines.append("provenance: " + ", ".join(bits))
    return "\n".join(lines)


# -- the CLI's handlers (tslip_vp/cli.py registers them) --------------------------------------
def _positive_float(text: str) -> float:
    import argparse
    import math
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number > 0")
    return v


def _fail(e: Exception) -> int:
    print(f"tslip-vp: {e}", file=sys.stderr)
    return 2


def cmd_report(args) -> int:
    try:
        make_report(args.bag, args.out, gif=args.gif or args.gif_all, namespace=args.namespace,
                    every=args.every, gif_whole=args.gif_all, gif_speed=args.gif_speed)
        return 0
    except BagError as e:
        return _fail(e)


def cmd_bag_info(args) -> int:
    try:
        print(bag_info(args.bag))
        return 0
    except BagError as e:
        return _fail(e)


def cmd_bag_repair(args) -> int:
    try:
        print(repair(args.bag, args.output))
        return 0
    except BagError as e:
        return _fail(e)


def add_commands(sub) -> None:
    """`report` and `bag info|repair` subcommands on an argparse subparsers object."""
    p = sub.add_parser("report", help="a recorded bag -> per-step table (CSV), PNG figures "
                       "[, GIF animation]")
    p.add_argument("bag", help="bag folder (or .mcap file)")
    p.add_argument("--out", help="output folder (default: <bag>_report next to the bag)")
    p.add_argument("--gif", action="store_true", help="also write run.gif: the ground change "
                   "from 2 steps before to 4 after it, in slow motion (0.25 s of simulation "
                   "per second)")
    p.add_argument("--gif-all", action="store_true", help="run.gif of the whole run")
    p.add_argument("--gif-speed", type=_positive_float, metavar="S", help="seconds of "
                   "simulation per second of GIF (default 0.25: 4x slow motion; 1: real time)")
    p.add_argument("--namespace", help="the simulation to report, if the bag holds several")
    p.add_argument("--every", type=int, default=1, help="print every n-th step")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("bag", help="inspect or repair a bag")
    bsub = p.add_subparsers(dest="bag_command", metavar="ACTION")
    q = bsub.add_parser("info", help="topics, counts, QoS, time range, provenance; says what "
                        "was recovered from a cut-short bag")
    q.add_argument("bag")
    q.set_defaults(func=cmd_bag_info)
    q = bsub.add_parser("repair", help="rewrite a (cut-short) bag into a complete one")
    q.add_argument("bag", help="the damaged bag (folder or .mcap)")
    q.add_argument("output", help="the new bag folder (must not exist)")
    q.set_defaults(func=cmd_bag_repair)
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])
