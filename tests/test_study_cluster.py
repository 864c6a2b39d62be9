"""The study engine on real Dask clusters (ehlib.studies.engine, ehlib.studies.runs): no mock.

* the same rows, bit for bit, on one local worker and on a real scheduler with two worker
  processes started from the environment's `dask` command, and the same study.csv;
* a worker killed with SIGKILL halfway through a study (while it holds jobs): the study still
  ends with every row;
* the client killed with SIGKILL halfway: its local workers go with it, and the same command
  again says `resuming: K of M jobs already done`, runs the others and writes the same file;
* a job that raises: reported with its key columns, listed in failed.csv, the others finish,
  no study.csv; once it passes, the rerun runs it alone.

Kept cheap: the rig's jobs are the baseline study's on the as-built rig (about a second a job
once a worker has compiled the rig, a few seconds before), the others a toy job
(tests/toy_study.py: a little linear algebra and a short sleep) registered as the study kind
``toy``. The local cluster of several workers is compared with this process in
tests/test_iterations.py and with one worker in benchmarks/study_engine.py.
"""
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import pandas as pd
import psutil
import pytest

from ehlib.cli import main
from ehlib.cli.study import regenerate
from ehlib.studies.jobs import csv_text
from ehlib.studies.kinds import KINDS, Axis, Kind, read_ints, read_names
from ehlib.studies.runs import RUNNERS
from tests.toy_study import toy_job

ROOT = pathlib.Path(__file__).resolve().parents[1]
DASK = pathlib.Path(sys.executable).parent / "dask"
BASELINE = ["study", "baseline", "--rigs", "as-built", "--seeds", "0-3", "--quiet"]


TOY = Kind("toy",
           (Axis("--designs", ("x", "y"), lambda t, o: read_names(t, o, ("x", "y")), "names"),
            Axis("--seeds", tuple(range(4)), read_ints, "seeds")),
           lambda a: [(d, s) for d in a["--designs"] for s in a["--seeds"]],
           lambda j: {"design": j[0], "seed": j[1]}, "toy.csv", "a toy study")
#: The command line with the toy study registered, for a client run as a process of its own.
TOY_CLIENT = ("import sys; from tests.test_study_cluster import TOY, toy_job, csv_text; "
              "from ehlib.studies.kinds import KINDS; KINDS['toy'] = TOY; "
              "from ehlib.studies.runs import RUNNERS; RUNNERS['toy'] = (toy_job, csv_text); "
              "from ehlib.cli import main; sys.exit(main(sys.argv[1:]))")


@pytest.fixture
def toy(monkeypatch):
    monkeypatch.setitem(KINDS, "toy", TOY)
    monkeypatch.setitem(RUNNERS, "toy", (toy_job, csv_text))


def toy_csv(jobs):
    """study.csv of the toy jobs, computed here."""
    return csv_text(pd.concat([toy_job(j) for j in jobs], ignore_index=True))


def records(out):
    """``{name: rows as JSON text}`` of a run folder's records (JSON text: NaN compares equal,
    and every float is its shortest repr, so equal text is equal bits)."""
    out = {p.name: json.loads(p.read_text()) for p in sorted((out / "jobs").glob("*.json"))}
    assert all(r["status"] == "done" for r in out.values())
    return {name: json.dumps(r["rows"]) for name, r in out.items()}


def wait_for(condition, timeout, what):
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and two worker processes (one thread each), from the `dask` command."""
    from dask.distributed import Client

    folder = tmp_path_factory.mktemp("cluster")
    file = folder / "scheduler.json"
    logs = open(folder / "cluster.log", "w")
    env = dict(os.environ, PYTHONPATH=str(ROOT))   # the toy job's module, for the scheduler too
    started = [subprocess.Popen([str(DASK), "scheduler", "--scheduler-file", str(file),
                                 "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                 "--dashboard-address", ":0"], stdout=logs, stderr=logs,
                                cwd=folder, env=env)]
    try:
        wait_for(file.exists, 60, "the scheduler")
        for k in range(2):
            started.append(subprocess.Popen(
                [str(DASK), "worker", "--scheduler-file", str(file), "--nthreads", "1",
                 "--nworkers", "1", "--no-dashboard", "--local-directory", str(folder),
                 "--name", f"worker-{k}"], stdout=logs, stderr=logs, cwd=folder, env=env))
        address = json.loads(file.read_text())["address"]
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:                       # the workers first: without a scheduler they wait for one
        for group in (started[1:], started[:1]):
            for p in group:
                p.terminate()
            for p in group:
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
        logs.close()


@pytest.fixture(scope="module")
def on_the_cluster(cluster, tmp_path_factory):
    """The baseline study's folder, run on the two-worker cluster."""
    out = tmp_path_factory.mktemp("remote")
    assert main(BASELINE + ["--out", str(out), "--scheduler", cluster]) == 0
    return out


def test_the_same_rows_on_one_local_worker_and_on_a_remote_cluster(on_the_cluster, tmp_path):
    one = tmp_path / "one"
    assert main(BASELINE + ["--out", str(one), "--workers", "1"]) == 0
    remote = records(on_the_cluster)
    assert len(remote) == 4 and records(one) == remote
    text = (on_the_cluster / "study.csv").read_text()
    assert (one / "study.csv").read_text() == text
    assert len(text.splitlines()) == 1 + 4 * 3                   # 3 profiles a seed
    workers = {json.loads(p.read_text())["worker"] for p in (on_the_cluster / "jobs").iterdir()}
    assert len(workers) == 2, workers                           # both remote workers ran jobs


def test_a_worker_killed_halfway_and_the_study_still_ends_with_every_row(cluster, toy, tmp_path):
    from dask.distributed import Client

    out = tmp_path / "killed-worker"
    argv = ["study", "toy", "--designs", "x,y", "--seeds", "0-4", "--out", str(out), "--quiet",
            "--scheduler", cluster]
    status = []
    study = threading.Thread(target=lambda: status.append(main(argv)))
    with Client(cluster, timeout="30s") as client:
        pids = client.run(os.getpid)
        study.start()

        def busy():
            held = client.processing()
            return [w for w in pids if held.get(w)]
        wait_for(lambda: not study.is_alive() or (
            busy() and len(list(out.glob("jobs/*.json"))) >= 2), 120,
            "two records with jobs still running")
        assert study.is_alive(), f"the study ended before the kill ({status})"
        os.kill(pids[busy()[0]], signal.SIGKILL)              # a worker that holds jobs
    study.join(timeout=180)
    assert status == [0]
    assert (out / "study.csv").read_text() == toy_csv([(d, s) for d in "xy" for s in range(5)])


def test_the_client_killed_halfway_then_the_same_command_resumes(toy, tmp_path, capsys):
    """Resumed as the scripts do it (study_runs.regenerate), which then copies study.csv to the
    committed file's place (here a folder of the test's own)."""
    out = tmp_path / "run"
    argv = ["study", "toy", "--designs", "x,y", "--seeds", "0-5", "--out", str(out), "--quiet",
            "--workers", "1"]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    process = subprocess.Popen([sys.executable, "-c", TOY_CLIENT, *argv], cwd=ROOT, env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    jobs = out / "jobs"
    wait_for(lambda: len(list(jobs.glob("*.json"))) >= 2, 120, "2 records")
    children = psutil.Process(process.pid).children(recursive=True)
    process.send_signal(signal.SIGKILL)
    process.wait()
    done = len(list(jobs.glob("*.json")))
    assert 2 <= done < 12 and not (out / "study.csv").exists()
    gone, alive = psutil.wait_procs(children, timeout=30)
    assert not alive, f"left behind: {alive}"                  # its local workers went too
    assert regenerate("toy", argv[2:], target=tmp_path / "toy.csv") == 0
    assert f"resuming: {done} of 12 jobs already done" in capsys.readouterr().out
    expected = toy_csv([(d, s) for d in "xy" for s in range(6)])
    assert (out / "study.csv").read_text() == expected
    assert (tmp_path / "toy.csv").read_text() == expected


def test_a_failing_job_is_reported_and_the_others_finish(toy, tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    argv = ["study", "toy", "--designs", "x", "--seeds", "12-14", "--out", str(out),
            "--workers", "1"]
    monkeypatch.setenv("EHLIB_TOY_FAILS", "13")
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "failed: design x, seed 13: ValueError: the toy job refuses seed 13" in err
    assert "3/3" in err and "1 failed" in err                   # the progress bar's count
    assert "1 of 3 jobs failed" in err and "study.csv not written" in err
    failed = pd.read_csv(out / "failed.csv")
    assert failed.to_dict("records") == [{"design": "x", "seed": 13, "error":
                                          "ValueError: the toy job refuses seed 13"}]
    assert not (out / "study.csv").exists()
    kept = {p.name: p.read_text() for p in (out / "jobs").glob("*.json")}
    monkeypatch.delenv("EHLIB_TOY_FAILS")
    assert main(argv + ["--quiet"]) == 0
    assert "resuming: 2 of 3 jobs already done" in capsys.readouterr().out
    for name, text in kept.items():                             # only the failed job ran again
        if '"status": "done"' in text:
            assert (out / "jobs" / name).read_text() == text
    assert (out / "study.csv").read_text() == toy_csv([("x", s) for s in (12, 13, 14)])
    assert not (out / "failed.csv").exists()
