"""The `dct` command (pyproject.toml's console script; `python -m dct` is the same):

    dct simulate [CASE|all|drive] [--step 1e-4] [--stop 3] [--set inst.param=value ...]
        [--out results/] [--controller other.fmu] [--rate inst=M ...] [--plain]   (simulate/cli.py)
    dct sweep CASE --param inst.param=SPEC ...                                  (sweep/cli.py)
    dct study gain|hydraulics|findings                                          (studies/cli.py)

This module builds the parser from each room's arguments and hands the parsed command to it.
"""

from __future__ import annotations

import argparse
import logging
import pathlib
import sys

from .simulate import cli as simulate_cli
from .studies import cli as studies_cli
from .sweep import cli as sweep_cli
from .sweep.execution import DaskMissing


def _version():
    """The installed distribution's version (pyproject.toml), or "source" for python/ on PYTHONPATH."""
    from importlib import metadata

    try:
        return metadata.version("dct-fmu")
    except metadata.PackageNotFoundError:
        return "source"


def build_parser(prog):
    """The parser of `dct`: simulate (simulate/cli.py), sweep (sweep/cli.py) and study
    (studies/cli.py)."""
    parser = argparse.ArgumentParser(prog=prog, description="DCT co-simulation (W2011)")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    simulate_cli.add_arguments(sub.add_parser("simulate", help="run reference cases (docs/MODEL.md §4)"))
    sweep_cli.add_arguments(
        sub.add_parser("sweep", help="a parameter sweep of one case, serial or on Dask (docs/SWEEPS.md)")
    )
    studies_cli.add_arguments(sub.add_parser("study", help="the shipped sweep studies (docs/SWEEPS.md)"))
    return parser


def main(argv=None):
    prog = "dct" if pathlib.Path(sys.argv[0]).name == "dct" else "python -m dct"
    parser = build_parser(prog)
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if getattr(args, "verbose", False) else logging.WARNING, format="%(name)s: %(message)s"
    )
    try:
        if args.command == "sweep":
            return sweep_cli.main(args)
        if args.command == "study":
            return studies_cli.main(args)
    except DaskMissing as e:
        print(f"dct {args.command}: {e}", file=sys.stderr)
        return 2
    return simulate_cli.main(args, parser)
