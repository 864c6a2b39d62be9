"""The studies as runs that lose nothing: ``python -m ehlib study KIND ... --out DIR``.

Each kind of study (:data:`KINDS`) is a product of axes (designs, rigs, seeds, ...), each with
the values the committed file was made with as its default; its jobs, in the order of that file,
run on the Dask engine (:mod:`ehlib.studies.engine`). The folder ``DIR`` holds the run:

* ``study.json`` -- the kind, the values of its axes, the number of jobs and the code's
  fingerprint (:func:`ehlib.studies.engine.code_fingerprint`): what the rows are of;
* ``jobs/NNNNNN-<labels>.json`` -- one record a job (:func:`ehlib.studies.engine.run_job`), written
  atomically as the job finishes: its rows exactly, or the error it raised;
* ``study.csv`` -- once every job is done: the rows of all, in the order of the jobs (the
  committed file's: sorted by the key columns in the order of the axes, then by stage), written
  as the committed files are (:func:`ehlib.studies.jobs.csv_text`, nine significant digits; the
  kernel-set study rounded to four decimals, :func:`ehlib.studies.jobs.fp_csv_text`);
* ``failed.csv`` -- when jobs failed: their key columns and errors (``study.csv`` is then not
  written: the same command reruns the failed jobs and only those).

Run again into the same folder, the same command resumes (``resuming: K of M jobs already
done``) and runs only the missing jobs; other arguments, or other code, are refused.
"""
from __future__ import annotations

import contextlib
import json
import os
import pathlib
import re
import sys
import time

import pandas as pd

from . import engine, jobs
from .kinds import KINDS, command, resolve

#: What runs one job of each kind of study (:data:`ehlib.studies.kinds.KINDS`), and how its
#: table is written: as the committed file holds it (:func:`ehlib.studies.jobs.csv_text`, nine
#: significant digits; the kernel-set study rounded to four decimals).
RUNNERS = {"seeds": (jobs.seed_job, jobs.csv_text),
           "baseline": (jobs.baseline_job, jobs.csv_text),
           "variants": (jobs.variant_job, jobs.csv_text),
           "order-map": (jobs.map_job, jobs.csv_text),
           "band": (jobs.band_set_job, jobs.csv_text),
           "diagnosis": (jobs.diagnosis_job, jobs.csv_text),
           "fp-spread": (jobs.fp_job, jobs.fp_csv_text),
           "open-choices": (jobs.open_choice_job, jobs.csv_text),
           "mechanism": (jobs.mechanism_job, jobs.csv_text)}


class Refused(ValueError):
    """A run the folder or the arguments do not allow; its message says why."""


# --------------------------------------------------------------------------------------------
# The folder of a run

def write_atomically(path, text):
    """Write ``text`` to ``path`` through a temporary file beside it, synced, then renamed: a
    reader (or a run killed halfway) sees the old file or the whole new one, never a part."""
    path = pathlib.Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def record_name(index, labels):
    """The file name of job ``index``'s record: its number and its key columns' values."""
    slug = "-".join(re.sub(r"[^A-Za-z0-9.=-]+", "_", str(v)) for v in labels.values())
    return f"{index:06d}-{slug}.json"


def claim(out, manifest):
    """Make ``out`` the folder of the run ``manifest`` describes, or check that it is.

    A new or empty folder gets ``study.json``; a folder holding the same study (same kind, axes
    and code) is resumed. :class:`Refused`, saying why, for a folder holding another study or
    anything but a study. Returns True when resuming.
    """
    out = pathlib.Path(out)
    path = out / "study.json"
    if path.exists():
        try:
            held = json.loads(path.read_text())
            held_command, held_code = command(held["study"], held["axes"]), held["code"]
        except (ValueError, KeyError, TypeError) as exc:
            raise Refused(f"--out {out}: {path.name} is not a study's ({exc})") from None
        asked = command(manifest["study"], manifest["axes"])
        if held_command != asked:
            raise Refused(f"--out {out}: holds another study, `{held_command}`; this command "
                          f"asks for `{asked}`: choose another folder")
        if held_code != manifest["code"]:
            raise Refused(f"--out {out}: its rows were computed by other code or packages "
                          f"(fingerprint {held_code}, now {manifest['code']}); rows of two "
                          f"versions are never mixed: choose another folder")
        return True
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise Refused(f"--out {out}: not an empty folder, and holds no study (no study.json): "
                      f"choose another folder")
    (out / "jobs").mkdir(parents=True, exist_ok=True)
    write_atomically(path, json.dumps(manifest, indent=1) + "\n")
    return False


def read_record(path):
    """The record in ``path``, or None when it is missing or unreadable."""
    try:
        return json.loads(pathlib.Path(path).read_text())
    except (OSError, ValueError):
        return None


def done_jobs(out, names):
    """The names (of ``names``) whose record in ``out/jobs`` says done."""
    return {n for n in names
            if (r := read_record(pathlib.Path(out) / "jobs" / n)) and r.get("status") == "done"}


def write_record(out, name, record):
    """Store a job's record in ``out/jobs/name`` (atomically)."""
    write_atomically(pathlib.Path(out) / "jobs" / name, json.dumps(record) + "\n")


def assemble(out, names, csv=jobs.csv_text):
    """``out/study.csv`` from the records ``names`` (every one done), in that order, written as
    the committed files are (``csv``: a table -> its text); returns the table."""
    tables = [engine.from_record(read_record(pathlib.Path(out) / "jobs" / n)["rows"])
              for n in names]
    table = pd.concat(tables, ignore_index=True)
    write_atomically(pathlib.Path(out) / "study.csv", csv(table))
    return table


def write_failures(out, failures):
    """``out/failed.csv``: one row a failed job (its key columns and error); removed when none
    failed."""
    path = pathlib.Path(out) / "failed.csv"
    if failures:
        write_atomically(path, pd.DataFrame(failures).to_csv(index=False))
    elif path.exists():
        path.unlink()


def describe(labels):
    """A job's key columns as words: ``design learning, seed 3``."""
    return ", ".join(f"{k} {v}" for k, v in labels.items())


# --------------------------------------------------------------------------------------------
# A run

def _progress(total, done, quiet, name):
    from tqdm import tqdm

    bar = tqdm(total=total, initial=done, unit="job", desc=name, file=sys.stderr,
               disable=quiet, dynamic_ncols=True)
    bar.set_postfix_str("0 failed", refresh=False)
    return bar


def _run_missing(out, kind, work, names, todo, client, bar):
    """Run the jobs ``todo`` (indices) on ``client``, storing each record as it comes; returns
    the failures (key columns and error, a list of dicts)."""
    failures = []
    job = RUNNERS[kind.name][0]
    for k, record in engine.outcomes(client, job, [work[i] for i in todo]):
        i = todo[k]
        labels = kind.labels(work[i])
        write_record(out, names[i], dict(record, job=labels))
        if record["status"] != "done":
            failures.append(dict(labels, error=record["error"]))
            bar.write(f"failed: {describe(labels)}: {record['error']}", file=sys.stderr)
            bar.set_postfix_str(f"{len(failures)} failed", refresh=False)
        bar.update(1)
    return failures


def run_study(name, given, out, scheduler=None, workers=None, quiet=False):
    """Run the study ``name`` (:data:`ehlib.studies.kinds.KINDS`) with the axes ``given`` (option -> text) into the
    folder ``out``, resuming an earlier run of the same study there; returns the exit status
    (0: ``study.csv`` written; 1: jobs failed, listed in ``failed.csv``; 130: interrupted).

    ``scheduler`` (or the variable ``EHLIB_SCHEDULER``) is a running Dask scheduler's address;
    without one, a local cluster of ``workers`` processes (default: this machine's cores).
    Bad arguments and a folder of another study raise a ``ValueError`` naming the argument.
    """
    kind = KINDS[name]
    scheduler = scheduler or os.environ.get("EHLIB_SCHEDULER") or None
    if scheduler and workers is not None:
        raise ValueError("--workers: a count of local workers; with --scheduler (or "
                         "EHLIB_SCHEDULER) the cluster's own workers run the jobs")
    if workers is not None and workers < 1:
        raise ValueError(f"--workers: must be at least 1, got {workers}")
    axes = resolve(kind, given)
    work = kind.jobs(axes)
    names = [record_name(i, kind.labels(j)) for i, j in enumerate(work)]
    manifest = {"study": name, "axes": axes, "jobs": len(work),
                "code": engine.code_fingerprint()}
    resuming = claim(out, manifest)
    done = done_jobs(out, names)
    if resuming:
        print(f"resuming: {len(done)} of {len(work)} jobs already done", flush=True)
    todo = [i for i, n in enumerate(names) if n not in done]
    failures, start = [], time.perf_counter()
    if todo:
        with contextlib.ExitStack() as stack:
            try:
                client = stack.enter_context(engine.connect(scheduler, workers))
            except ValueError as exc:         # "scheduler: ..." or "workers: ...": the options
                raise ValueError(f"--{exc}") from None
            bar = stack.enter_context(_progress(len(work), len(done), quiet, name))
            try:
                failures = _run_missing(out, kind, work, names, todo, client, bar)
            except KeyboardInterrupt:
                print(f"interrupted: {len(done_jobs(out, names))} of {len(work)} jobs done in "
                      f"{out}; the same command resumes", file=sys.stderr)
                return 130
    write_failures(out, failures)
    if failures:
        print(f"{len(failures)} of {len(work)} jobs failed (listed in "
              f"{pathlib.Path(out) / 'failed.csv'}); study.csv not written: the same command "
              f"reruns them", file=sys.stderr)
        return 1
    table = assemble(out, names, RUNNERS[name][1])
    print(f"wrote {pathlib.Path(out) / 'study.csv'}: {len(table)} rows of {len(work)} jobs "
          f"({len(todo)} run now, in {time.perf_counter() - start:.0f} s)", flush=True)
    return 0
