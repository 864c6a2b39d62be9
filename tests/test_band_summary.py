"""The band study's summary (ehlib.report.summaries.band_summary): medians over seeds with their spread."""
import numpy as np
import pandas as pd

from ehlib.report import summaries
from ehlib.studies import kinds
from ehlib.files.csv_tables import DATA_DIR


def _choice():
    bands = pd.read_csv(DATA_DIR / "band_study.csv", keep_default_na=False, na_values=[""])
    return bands[bands.set == "choice"]


def test_per_seed_rows_are_each_seeds_final_input_and_error_ratio():
    table = _choice()
    per_seed = summaries.band_per_seed(table)
    assert len(per_seed) == table.groupby(["band", "seed"]).ngroups
    row = per_seed.iloc[0]
    cell = table[(table.band == row.band) & (table.seed == row.seed)].set_index("stage")
    last = f"iteration {kinds.ITERATIONS}"
    assert row.rms_ratio == cell.loc[last, "rms_error_um"] / cell.loc["nominal", "rms_error_um"]
    assert row.input_55_95_hz_um == cell.loc[last, "input_55_95_hz_um"]


def test_the_summary_gives_each_median_with_the_quartiles_over_seeds():
    table = _choice()
    per_seed, summary = summaries.band_per_seed(table), summaries.band_summary(table)
    assert list(summary.band) == list(dict.fromkeys(table.band))
    for column in ("rms_ratio", "max_ratio", "input_0_55_hz_um", "input_peak_um", "spool_peak"):
        by_band = per_seed.groupby("band", sort=False)[column]
        assert np.allclose(summary[column], by_band.median())
        assert np.allclose(summary[f"{column}_q25"], by_band.quantile(0.25))
        assert np.allclose(summary[f"{column}_q75"], by_band.quantile(0.75))
        assert np.all(summary[f"{column}_q25"] <= summary[column])
        assert np.all(summary[column] <= summary[f"{column}_q75"])
    assert list(summary.seeds) == list(per_seed.groupby("band", sort=False).size())
    assert list(summary.improved) == list(per_seed.groupby("band", sort=False).improved.sum())
