"""Command line of tslip_vp (placeholder: only ``run`` for now).

``./tslip-vp run`` runs the default scenario through
``tslip_vp.core.engine.main_default()``. The core is imported lazily so that
``--help`` works before (or without) it.
"""

import argparse
import sys


def _cmd_run(args):
    try:
        from tslip_vp.core import engine
    except Exception as exc:  # ImportError or an error inside the module
        print(f'tslip-vp run: cannot import tslip_vp.core.engine: {exc!r}', file=sys.stderr)
        return 1
    main_default = getattr(engine, 'main_default', None)
    if main_default is None:
        print('tslip-vp run: tslip_vp.core.engine has no main_default()', file=sys.stderr)
        return 1
    rc = main_default()
    return rc if isinstance(rc, int) else 0


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog='tslip-vp',
        description='TSLIP + virtual point running biped simulation.')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    p_run = sub.add_parser('run', help='run the default scenario and print the per-step table')
    p_run.set_defaults(func=_cmd_run)
    args = parser.parse_args(argv)
    if getattr(args, 'func', None) is None:
        parser.print_help()
        return 2
    return args.func(args)


if __name__ == '__main__':
    sys.exit(main())
