"""The in-service checks over seeds (``scripts/service_study.py``, ``data/service_study.csv``):
the committed study is complete, and its first seed is what the script gives today (about 30
seconds). Chapter 11 glues its statistics (:func:`ehlib.report.tables.glue_from`, re-read by
``tests/test_glue_sources.py``)."""
import importlib.util
import pathlib

import numpy as np
import pandas as pd
import pytest

from ehlib.report import follower

ROOT = pathlib.Path(__file__).resolve().parents[1]
SPEC = importlib.util.spec_from_file_location("service_study",
                                              ROOT / "scripts" / "service_study.py")
study = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(study)


@pytest.fixture(scope="module")
def committed():
    return pd.read_csv(study.OUT, keep_default_na=False, na_values=[""])


def test_the_committed_study_has_every_seed_and_every_run(committed):
    assert list(committed.columns) == study.COLUMNS
    assert tuple(sorted(set(committed["seed"]))) == study.SEEDS
    runs = 3 + len(study.BETWEEN) + 1 + 3 * len(study.faults(7.0))
    for seed, rows in committed.groupby("seed"):
        refused = rows["refused"].notna()
        assert ((len(rows) == 1 and refused.all())
                or (len(rows) == runs and not refused.any())), seed


def test_a_seed_of_the_study_is_what_the_script_gives(committed):
    seed = study.SEEDS[0]
    fresh = pd.DataFrame(study.trial(seed)).reindex(columns=study.COLUMNS)
    kept = committed[committed["seed"] == seed].reset_index(drop=True)
    assert len(fresh) == len(kept)
    assert list(fresh["condition"]) == list(kept["condition"])
    for column in ("worse", "trips"):
        assert list(fresh[column]) == list(kept[column]), column
    for column in ("speed", "own_um", "plugged_um", "ratio", "learnt_um", "back_um",
                   "healthy_back_um", "back_ratio", "radius"):
        np.testing.assert_allclose(fresh[column].to_numpy(float), kept[column].to_numpy(float),
                                   rtol=2e-5, err_msg=column)


def test_the_summary_refuses_a_table_that_is_not_the_study():
    with pytest.raises(ValueError, match="table"):
        follower.service_summary(pd.DataFrame({"condition": ["designed"]}))
