"""The study engine (ehlib.studies.engine, ehlib.studies.runs, `python -m ehlib study`), without a cluster.

Records keep every value bit for bit; the axes are read and written back as the command line
spells them; a run folder holds one study and refuses another (other arguments, other code,
a folder that is no study's); bad arguments are messages naming them. The tests that start
Dask (a local cluster, a real scheduler with two worker processes, a killed client, a killed
worker, a failing job) are in tests/test_study_cluster.py.
"""
import json
import pathlib

import numpy as np
import pandas as pd
import pytest

from ehlib.studies import engine, kinds, runs
from ehlib.experiments.designs import design
from ehlib.cli import main
from ehlib.studies.kinds import KINDS, command, format_values, read_bands, read_ints, resolve
from ehlib.studies.runs import Refused, claim


def test_seed_lists_are_read_and_written_back():
    assert read_ints("0-3,7", "--seeds") == [0, 1, 2, 3, 7]
    assert read_ints("1000-1002", "--seeds") == [1000, 1001, 1002]
    assert read_ints("none", "--fresh-seeds", empty=True) == []
    assert format_values([0, 1, 2, 3, 7, 9, 10]) == "0-3,7,9-10"
    assert format_values([]) == "none"
    assert read_bands("9,12,none", "--bands") == [9, 12, None]
    assert format_values([9, 12, None]) == "9,12,none"
    for text in ("0-199", "5", "0,2,4-6"):
        assert format_values(read_ints(text, "--seeds")) == text


@pytest.mark.parametrize("call, option", [
    (lambda: read_ints("5-2", "--seeds"), "--seeds"),
    (lambda: read_ints("a", "--seeds"), "--seeds"),
    (lambda: read_ints("-1", "--seeds"), "--seeds"),
    (lambda: read_ints("none", "--seeds"), "--seeds"),
    (lambda: read_bands("9,x", "--bands"), "--bands"),
    (lambda: resolve("seeds", {"--designs": "learning,nope"}), "--designs"),
    (lambda: resolve("seeds", {"--rigs": "sized"}), "--rigs"),
    (lambda: resolve("order-map", {"--orders": "0,2"}), "--orders"),
    (lambda: resolve("order-map", {"--noises": "loud"}), "--noises"),
    (lambda: resolve("band", {"--seeds": "0", "--bands": "none", "--fresh-seeds": "none",
                              "--core-types": "own"}), "--core-types"),
])
def test_a_bad_axis_value_names_its_option(call, option):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value).startswith(option + ":"), str(info.value)


def test_the_default_jobs_are_the_committed_files_in_their_order():
    """Defaults: the module's constants, in the committed file's order (key columns in the order
    of the axes); the scripts regenerate the committed files with them."""
    def jobs(name, given=None):
        return KINDS[name].jobs(resolve(name, given or {}))

    assert jobs("seeds") == kinds.seed_jobs()
    first, second = kinds.SEEDS[:2]
    assert jobs("seeds")[:2] == [(kinds.STUDY_DESIGNS[0], first), (kinds.STUDY_DESIGNS[0], second)]
    assert jobs("order-map") == [(c, s) for c in kinds.map_cells() for s in kinds.MAP_SEEDS]
    assert len(jobs("baseline")) == 5 * len(kinds.SEEDS)
    band = jobs("band")
    assert band[:2] == [("choice", 9, 0), ("choice", 9, 1)]
    assert band[-1] == ("fresh", design("learning").band, 1009) and len(band) == 6 * 10 + 10
    assert jobs("variants")[0] == ("as-built", "paper-output", first)
    assert len(jobs("variants")) == 5 * 4 * 20
    assert jobs("diagnosis")[0] == ("exact", "output", "as-built", first)
    assert len(jobs("diagnosis")) == len(kinds.RUNGS) * 2 * 2 * 20
    choices = jobs("open-choices")
    assert choices[0] == ("screen", "as written", "output", "as-built", 0)
    assert len(choices) == (len(kinds.OPEN_CHOICES) * 2 * 5 * 5
                            + len(kinds.JUDGED_CHOICES) * 2 * 5 * 20)
    assert choices[-1] == ("judge", kinds.JUDGED_CHOICES[-1], "input", "paper-matched",
                           kinds.SEEDS[-1])
    assert jobs("mechanism")[0] == ("as-built", first) and len(jobs("mechanism")) == 5 * 20
    assert jobs("fp-spread")[0] == ("own", "paper-output", (0, 1, 2, 3, 4))
    assert jobs("seeds", {"--designs": "learning", "--seeds": "0-5"}) == [
        ("learning", s) for s in range(6)]


def test_every_kind_labels_its_jobs_with_the_committed_files_key_columns():
    committed = {"seeds": "design,seed", "baseline": "variant,seed",
                 "variants": "variant,design,seed",
                 "order-map": "order,revolutions,excitation_um,scheduling,noise,seed",
                 "band": "set,band,seed", "fp-spread": "core_type,design,seeds",
                 "diagnosis": "rung,scheduling,rig,seed",
                 "open-choices": "seeds,choice,scheduling,rig,seed", "mechanism": "rig,seed"}
    for name, kind in KINDS.items():
        job = kind.jobs(resolve(name, {}))[0]
        assert ",".join(kind.labels(job)) == committed[name]


def _bits(series):
    return np.asarray(series, dtype=float).view(np.int64).tolist()


def test_a_record_keeps_every_value_bit_for_bit():
    """Through JSON, as the run folders store it: floats to the last bit (NaN, infinities,
    -0.0, subnormals, the shortest and longest reprs), dtypes, strings with missing values."""
    values = [0.1 + 0.2, -0.0, 5e-324, float("inf"), float("nan"), 1 / 3, 163.78864999999999]
    table = pd.DataFrame({"design": pd.Series(["a", None, "c", "d", "e", "f", "g"], dtype="str"),
                          "seed": np.arange(7, dtype=np.int64), "value": values,
                          "accepted": [True, False] * 3 + [True],
                          "order": [np.nan, 2.0, 18.0, np.nan, 4.0, 8.0, 2.0]})
    back = engine.from_record(json.loads(json.dumps(engine.to_record(table))))
    pd.testing.assert_frame_equal(table, back, check_exact=True)
    assert _bits(back["value"]) == _bits(table["value"])
    assert [str(t) for t in back.dtypes] == [str(t) for t in table.dtypes]


def test_a_job_whose_rows_cannot_be_stored_exactly_fails_loudly():
    record = engine.run_job(lambda job: pd.DataFrame({"z": [1 + 2j]}), None, one_thread=False)
    assert record["status"] == "failed" and "rows" not in record
    assert "complex" in record["error"]


def test_a_job_that_raises_is_a_failed_record_with_its_error():
    def job(j):
        raise ValueError(f"seed {j}: no")

    record = engine.run_job(job, 3, one_thread=False)
    assert record["status"] == "failed" and record["error"] == "ValueError: seed 3: no"
    assert "Traceback" in record["traceback"] and record["code"] == engine.code_fingerprint()


def _manifest(name="baseline", given=None, code=None):
    return {"study": name, "axes": resolve(name, given or {"--seeds": "0-1"}), "jobs": 0,
            "code": code or engine.code_fingerprint()}


def test_a_run_folder_holds_one_study(tmp_path):
    out = tmp_path / "run"
    assert claim(out, _manifest()) is False                        # new: claimed
    assert (out / "study.json").exists() and (out / "jobs").is_dir()
    assert claim(out, _manifest()) is True                         # the same study: resumed
    with pytest.raises(Refused, match="holds another study, `study baseline --rigs "
                                      "as-built,sized,fast-inner,saturating,paper-matched --seeds 0-1`"):
        claim(out, _manifest(given={"--seeds": "0-2"}))
    with pytest.raises(Refused, match="holds another study"):
        claim(out, _manifest("seeds", {"--seeds": "0-1"}))
    with pytest.raises(Refused, match="other code or packages"):
        claim(out, _manifest(code="0123456789abcdef"))
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    with pytest.raises(Refused, match="not an empty folder, and holds no study"):
        claim(tmp_path / "other", _manifest())
    (out / "study.json").write_text("{not json")
    with pytest.raises(Refused, match="study.json is not a study's"):
        claim(out, _manifest())


def test_a_record_counts_as_done_only_when_whole_and_done(tmp_path):
    claim(tmp_path, _manifest())
    names = ["000000-a.json", "000001-b.json", "000002-c.json", "000003-d.json"]
    runs.write_record(tmp_path, names[0], {"status": "done", "rows": {}})
    runs.write_record(tmp_path, names[1], {"status": "failed", "error": "x"})
    (tmp_path / "jobs" / names[2]).write_text('{"status": "do')      # cut short by hand
    assert runs.done_jobs(tmp_path, names) == {names[0]}
    assert not list((tmp_path / "jobs").glob(".*.tmp"))           # no temporary file left


def test_the_command_refuses_a_folder_of_other_arguments(tmp_path, capsys):
    claim(tmp_path, _manifest(given={"--seeds": "0-1", "--rigs": "as-built"}))
    status = main(["study", "baseline", "--rigs", "as-built", "--seeds", "0-2", "--out",
                   str(tmp_path), "--quiet"])
    err = capsys.readouterr().err
    assert status == 2 and "Traceback" not in err
    assert err.startswith(f"error: --out {tmp_path}: holds another study, `study baseline "
                          "--rigs as-built --seeds 0-1`; this command asks for `study baseline "
                          "--rigs as-built --seeds 0-2`")
    assert not (tmp_path / "study.csv").exists()


@pytest.mark.parametrize("argv, message", [
    (["seeds", "--designs", "learning,nope"], "--designs: unknown 'nope'; known: learning"),
    (["seeds", "--rigs", "sized"], "--rigs: the seeds study has no such axis"),
    (["seeds", "--seeds", "9-3"], "--seeds: expected whole numbers"),
    (["seeds", "--workers", "0"], "--workers: must be at least 1"),
    (["seeds", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--workers: a count"),
    (["seeds", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler: cannot reach tcp://127.0.0.1:1"),
    (["seeds", "--scheduler", "localhost"], "--scheduler: cannot reach localhost"),
    (["band", "--fresh-seeds", "x"], "--fresh-seeds: expected whole numbers"),
], ids=["design", "axis", "range", "workers", "both", "refused", "no-port", "fresh"])
def test_bad_arguments_are_messages_naming_them(argv, message, tmp_path, capsys):
    status = main(["study", *argv, "--out", str(tmp_path / "run"), "--quiet"])
    err = capsys.readouterr().err
    assert status == 2 and "Traceback" not in err
    assert err.startswith(f"error: {message}"), err


def test_the_scheduler_may_come_from_the_environment(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("EHLIB_SCHEDULER", "tcp://127.0.0.1:1")
    status = main(["study", "baseline", "--seeds", "0", "--out", str(tmp_path), "--quiet"])
    assert status == 2
    assert capsys.readouterr().err.startswith("error: --scheduler: cannot reach tcp://127.0.0.1:1")


def test_the_command_line_reads_every_kinds_options():
    assert set(kinds.axis_options()) == {a.option for k in KINDS.values() for a in k.axes}
    assert command("seeds", resolve("seeds", {"--designs": "learning", "--seeds": "0-5"})) == (
        "study seeds --designs learning --seeds 0-5")
    assert command("order-map", resolve("order-map", {"--noises": "as built"})).endswith(
        "--noises 'as built' --seeds 0-2")


def test_the_fingerprint_covers_the_files_ehlib_reads():
    from ehlib.files import csv_tables
    from ehlib.report import paper
    from ehlib.rig import cam, inner_controllers, params

    read = {cam.CAM_FILE, inner_controllers.CONTROLLER_FILE, paper.REPORTED_FILE,
            params.PARAMETER_FILE, params.VARIANT_FILE}
    assert {csv_tables.DATA_DIR / name for name in engine.INPUT_FILES} == read
    assert len(engine.code_fingerprint()) == 16


def test_one_blas_thread_holds_openblas_at_one_thread_and_gives_the_others_back():
    from ehlib.studies.environment import one_blas_thread, openblas_threads

    before = openblas_threads()
    assert before                                   # the numpy and scipy wheels ship OpenBLAS
    with one_blas_thread():
        assert set(openblas_threads().values()) == {1}
    assert openblas_threads() == before


@pytest.mark.parametrize("script, kinds", [
    ("seed_study.py", ["baseline", "seeds"]), ("variant_study.py", ["variants"]),
    ("order_map.py", ["order-map"]), ("band_study.py", ["band"]),
    ("fp_spread.py", ["fp-spread"]), ("paper_diagnosis.py", ["diagnosis"]),
    ("open_choices.py", ["open-choices"]), ("mechanism_study.py", ["mechanism"])])
def test_the_scripts_are_the_study_command_writing_the_committed_files(script, kinds):
    text = (pathlib.Path(__file__).resolve().parents[1] / "scripts" / script).read_text()
    doc = text.split('"""')[1]
    for kind in kinds:
        assert f'"{kind}"' in text and f"python -m ehlib study {kind}" in doc
        assert f"data/{KINDS[kind].file}" in " ".join(doc.split()), (script, kind)
