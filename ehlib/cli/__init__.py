"""The command line, ``python -m ehlib COMMAND``: the book's experiments and your own machine's job.
A table of the commands; a command's module is loaded only to parse its arguments and run it."""
from __future__ import annotations

import argparse
import importlib
import shlex
import sys

__all__ = ["main", "run", "COMMANDS", "book", "machine", "study", "commands", "arguments"]

#: The commands: name -> (the module of :mod:`ehlib.cli` that parses and runs it, one line of
#: help). ``python -m ehlib --help`` prints this table without loading any of them.
COMMANDS = {
    "baseline": ("book", "the time-invariant baseline of Section 3"),
    "reproduce": ("book", "baseline and successive iterations (Table 1, Fig. 4-9)"),
    "linearise": ("book", "the rig's exact linear periodic model about a nominal input, as a "
                          "model file (what only a simulator has)"),
    "designs": ("book", "list the designs and their settings"),
    "rigs": ("book", "list the rig variants and their parameter overrides"),
    "nominal": ("machine", "the nominal input and output of a raw log (its periodic mean, with "
                           "standard errors)"),
    "fit": ("machine", "fit a periodic ARX model (eq. 13) to a CSV log"),
    "validate": ("machine", "one-step and free-run fit of a model on a second log"),
    "design": ("machine", "the repetitive controller of eq. (15) and its feedforward (or the "
                          "learning law), checked and written"),
    "check": ("machine", "the radii of the controllers designed on a model, by their names, with "
                         "their verdicts"),
    "family": ("machine", "join controllers designed at several speeds into one that schedules "
                          "between them, its scheduled loop checked"),
    "export": ("machine", "a controller (or a family) as integer tables: C, JSON or CSV"),
    "learn": ("machine", "the next trial's input from a measured trial (norm-optimal learning)"),
    "study": ("study", "run a study on the Dask engine into a folder that keeps every finished "
                       "job (the same command resumes)"),
}

DESCRIPTION = ("Command line: the book's experiments (baseline, reproduce) and your own "
               "machine's job (nominal, fit, validate, design, check, family, export, learn); "
               "`python -m ehlib COMMAND --help` for one command.")


def _table_parser():
    parser = argparse.ArgumentParser(prog="python -m ehlib", description=DESCRIPTION)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (_, help_text) in COMMANDS.items():
        sub.add_parser(name, help=help_text, add_help=False)
    return parser


def main(argv=None):
    """Run ``python -m ehlib`` with the arguments ``argv`` (default ``sys.argv[1:]``); returns
    the exit status (a usage error exits with status 2, as argparse does)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    table = _table_parser()
    if not argv or argv[0] not in COMMANDS:
        table.parse_args(argv[:1])                # --help, or the usage error for an unknown one
        return 2                                  # pragma: no cover - parse_args exits
    name = argv[0]
    module = importlib.import_module(f"{__name__}.{COMMANDS[name][0]}")
    return module.run(name, argv[1:])


def run(line):
    """Run one command line ``python -m ehlib ...`` in this process, as a shell would: its output
    printed, its exit status returned (a notebook walks the command line with it).

    Parameters
    ----------
    line : str
        The command line, starting ``python -m ehlib`` (quoted as a POSIX shell quotes).

    Returns
    -------
    int
        The exit status (0: done, 1: refused, 2: an error, with its message).

    Raises
    ------
    ValueError
        ``line`` not a ``python -m ehlib`` command line.
    """
    words = shlex.split(line) if isinstance(line, str) else []
    if words[:3] != ["python", "-m", "ehlib"]:
        raise ValueError(f"line: expected 'python -m ehlib ...', got {line!r}")
    try:
        status = main(words[3:])
    except SystemExit as exc:                     # argparse's usage errors: status 2
        status = int(exc.code or 0)
    if status:
        print(f"(exit status {status})")
    return status
