"""``study seeds|baseline|variants|order-map|band|fp-spread --out DIR [--seeds 0-199] [--designs
a,b] [--rigs ...] [--scheduler tcp://HOST:PORT] [--workers K] [--quiet]`` runs a study on the Dask
engine (:mod:`ehlib.studies.runs`): a local cluster on this machine's cores, or the running
cluster of ``--scheduler`` (or ``EHLIB_SCHEDULER``). Every finished job is kept in ``DIR``; the
same command again resumes, other arguments into the same folder are refused; ``DIR/study.csv``
has the columns and order of the committed file of that study. Exit status 1 when jobs failed
(``DIR/failed.csv``); an error in the arguments is a message, exit status 2 (never a traceback).

:func:`regenerate` is what ``scripts/*.py`` run: the study into ``_build/studies/NAME``, then its
``study.csv`` copied to the committed file under ``data/``.
"""
from __future__ import annotations

import argparse
import pathlib

from ..files.csv_tables import DATA_DIR
from ..studies.engine import cores
from ..studies.kinds import KINDS, axis_options, format_values
from . import COMMANDS
from .arguments import reported


def parser(name="study"):
    """The argument parser of ``study``: its kinds and every kind's axes (the defaults are the
    values each committed file was made with)."""
    p = argparse.ArgumentParser(prog="python -m ehlib study", description=COMMANDS["study"][1])
    p.add_argument("kind", choices=list(KINDS), help=_escaped("; ".join(
        f"{k.name}: {k.summary} (data/{k.file})" for k in KINDS.values())))
    for option, kinds in axis_options().items():
        axes = [(kind, a) for kind in kinds for a in KINDS[kind].axes if a.option == option]
        p.add_argument(option, default=None, metavar="VALUES", help=_escaped("; ".join(
            f"{kind}: {a.help} (default {format_values(a.default)})" for kind, a in axes)))
    p.add_argument("--out", required=True, help="folder of the run: study.json, one record "
                                                "a finished job, study.csv")
    p.add_argument("--scheduler", default=None,
                   help="address of a running Dask scheduler, tcp://HOST:PORT (default: "
                        "$EHLIB_SCHEDULER, else a local cluster)")
    p.add_argument("--workers", type=int, default=None,
                   help=f"worker processes of the local cluster (default: the cores, {cores()})")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def _escaped(text):
    """``text`` as argparse help: its own ``%`` (``scalings 5-100%``) doubled, since argparse
    formats help strings with ``%``."""
    return text.replace("%", "%%")


def run(name, argv):
    """Parse ``argv`` for ``study`` and run the study; returns the exit status."""
    args = parser().parse_args(list(argv))
    return reported(_study, args)


def _dest(option):
    return option.lstrip("-").replace("-", "_")


def _study(args):
    from ..studies.runs import run_study              # the simulations, loaded to run them

    given = {option: getattr(args, _dest(option)) for option in axis_options()
             if getattr(args, _dest(option)) is not None}
    return run_study(args.kind, given, args.out, scheduler=args.scheduler, workers=args.workers,
                     quiet=args.quiet)


def regenerate(name, argv=(), target=None):
    """What ``scripts/*.py`` run: ``python -m ehlib study NAME --out _build/studies/NAME
    [argv]`` (``argv`` may give another ``--out``), then its ``study.csv`` copied to ``target``
    (default: the committed file, ``data/<file>`` of :data:`ehlib.studies.kinds.KINDS`).
    Returns the exit status."""
    from ..studies.runs import write_atomically

    argv = list(argv)
    if "--out" not in argv:
        argv += ["--out", str(DATA_DIR.parent / "_build" / "studies" / name)]
    out = pathlib.Path(argv[argv.index("--out") + 1])
    status = run("study", [name, *argv])
    if status == 0:
        target = DATA_DIR / KINDS[name].file if target is None else pathlib.Path(target)
        write_atomically(target, (out / "study.csv").read_text())
        print(f"copied to {target}")
    return status
