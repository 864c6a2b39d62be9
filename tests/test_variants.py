"""Rig variants (data/rig_variants.csv): loading, errors, command line, and what each is built for.

Each variant builds one H-infinity design (some seconds, cached per process); the saturating
baseline is the one long test (a few seconds).
"""
import numpy as np
import pytest

from ehlib.rig.simulator import Rig
from ehlib.rig import cam, inner_loop, variant_facts
from ehlib.studies import jobs, rig_facts
from ehlib.cli import main
from ehlib.rig.params import (load_rig_parameters, rig_variants, variant_overrides,
                                 variant_table, resolve_parameters)
from ehlib.experiments.baseline import run_baseline
from ehlib.experiments.procedure import reproduce

NAMES = list(rig_variants())
KNOWN = "known: as-built, sized, fast-inner, saturating, paper-matched"


def test_the_variants_are_documented():
    assert NAMES[:4] == ["as-built", "sized", "fast-inner", "saturating"]
    for name, description in rig_variants().items():
        assert description.strip(), name
    for row in variant_table():
        assert row["reason"].strip(), row


def test_as_built_is_the_default_rig_exactly():
    assert variant_overrides("as-built") == {}
    assert load_rig_parameters(variant="as-built") == load_rig_parameters()
    assert resolve_parameters() == load_rig_parameters()


@pytest.mark.parametrize("name", NAMES)
def test_every_variant_loads_and_runs(name):
    params = load_rig_parameters(variant=name)
    overrides = variant_overrides(name)
    default = load_rig_parameters()
    assert {k for k in params if params[k] != default[k]} == set(overrides)
    for key, value in overrides.items():
        assert params[key] == value
    r = np.tile(cam.reference(9.6e-3), 2)
    x_am = Rig(seed=3, variant=name).run(r)
    assert x_am.shape == r.shape and np.all(np.isfinite(x_am))
    assert 8.5e-3 < x_am.max() < 10.5e-3              # the inner loop follows the cam roughly
    np.testing.assert_array_equal(Rig(seed=3, params=params).run(r), x_am)


def test_overrides_apply_on_top_of_a_variant():
    params = load_rig_parameters(variant="sized", moving_mass=40.0)
    assert params["moving_mass"] == 40.0
    assert params["piston_area"] == variant_overrides("sized")["piston_area"]


@pytest.mark.parametrize("call", [
    lambda: load_rig_parameters(variant="no-such-rig"),
    lambda: variant_overrides("no-such-rig"),
    lambda: Rig(seed=0, variant="no-such-rig"),
    lambda: run_baseline(seed=0, variant="no-such-rig"),
    lambda: reproduce(seed=0, iterations=0, variant="no-such-rig"),
], ids=["load", "overrides", "Rig", "run_baseline", "reproduce"])
def test_an_unknown_variant_names_the_known_ones(call):
    message = f"variant: unknown rig variant 'no-such-rig' \\({KNOWN}\\)"
    with pytest.raises(ValueError, match=message):
        call()


def test_params_and_variant_together_are_refused():
    params = load_rig_parameters()
    with pytest.raises(ValueError, match="params, variant"):
        Rig(seed=0, params=params, variant="sized")
    with pytest.raises(ValueError, match="params, variant"):
        reproduce(seed=0, iterations=0, params=params, variant="sized")


def test_sized_keeps_the_nose_load_below_two_thirds_of_supply():
    as_built = variant_facts.cam_demand(load_rig_parameters())
    sized = variant_facts.cam_demand(load_rig_parameters(variant="sized"))
    assert as_built["nose_load"] > 0.9                 # today: 94% of supply
    assert sized["nose_load"] <= 0.7                   # design practice: at most about 2/3
    assert sized["spool_demand"] < 1.0                 # and the larger valve still feeds it


def test_fast_inner_is_faster_within_its_margins():
    as_built = inner_loop.loop_margins(load_rig_parameters())
    fast = inner_loop.loop_margins(load_rig_parameters(variant="fast-inner"))
    assert fast["bandwidth_hz"] > as_built["bandwidth_hz"] + 20.0
    assert fast["crossover_hz"] > as_built["crossover_hz"]
    assert fast["sensitivity_peak"] <= 2.0
    assert fast["gain_margin_db"] >= 6.0 and fast["phase_margin_deg"] >= 45.0
    assert fast["spectral_radius"] < 1.0


def test_linear_facts_of_the_as_built_rig():
    facts = variant_facts.linear_facts("as-built")
    assert facts["hydraulic_frequency_hz"] == pytest.approx(108.8, abs=0.1)
    assert facts["oil_column_frequency_hz"] == pytest.approx(107.5, abs=0.5)
    assert facts["velocity_constant"] == pytest.approx(25.4, abs=0.05)
    assert facts["position_pole"] == pytest.approx(facts["velocity_constant"], rel=0.05)
    assert facts["velocity_constant"] < facts["velocity_limit"]
    labels = [m["mode"].split(" ")[0] for m in facts["modes"]]
    assert labels == ["common-mode", "position", "oil", "main", "pilot", "torque-motor"]
    assert len(facts["po_harmonics"]) == 10
    assert facts["po_harmonics"][0] == pytest.approx(0.98, abs=0.01)
    assert facts["cam_nose_load"] == pytest.approx(0.94, abs=0.01)


def test_saturating_baseline_grows_like_the_paper():
    facts = rig_facts.baseline_facts("saturating")
    assert facts["growth"] >= 1.8
    assert facts["tracked_spool_on_stop"] > 0.0        # the spool sits on its stop


def test_command_line_lists_the_rigs(capsys):
    assert main(["rigs"]) == 0
    out = capsys.readouterr().out
    for name, description in rig_variants().items():
        assert f"{name} " in out and description in out
    assert "valve_rated_flow = 10.0 L/min" in out


def test_command_line_refuses_an_unknown_rig(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["baseline", "--out", str(tmp_path), "--rig", "no-such-rig"])
    assert "invalid choice" in capsys.readouterr().err


def test_a_cell_of_the_variant_study_reproduces_its_file():
    """The chapter reads data/variant_study.csv (`python -m ehlib study variants`); one cell
    rerun here."""
    import pandas as pd
    from ehlib.files.csv_tables import DATA_DIR
    from ehlib.studies import jobs, kinds

    from tests.claims import compare_rows

    stored = pd.read_csv(DATA_DIR / "variant_study.csv", keep_default_na=False, na_values=[""])
    seed = kinds.SEEDS[1]
    cell = stored[(stored.variant == "sized") & (stored.design == "learning")
                  & (stored.seed == seed)]
    fresh = jobs.variant_job(("sized", "learning", seed)).round(4)
    assert len(cell) == len(fresh) == 3
    fresh["verdict"] = fresh["verdict"].replace("", np.nan)
    # at the precision the chapter shows them (µm to the unit, prediction errors to 0.01 µm),
    # with the tolerances of tests/tolerances.csv (the learning design's results move with rounding)
    problems = compare_rows("variant_study.csv", cell, fresh,
                            ["max_error_um", "rms_error_um", "nonrepeatable_rms_um",
                             "candidate_max_um", "candidate_rms_um", "pe_periodic_nose_um",
                             "pe_lti_nose_um", "verdict"],
                            decimals={"pe_periodic_nose_um": 2, "pe_lti_nose_um": 2})
    assert not problems, "\n".join(problems)


def test_command_line_reproduce_runs_on_a_variant(tmp_path):
    import pandas as pd

    assert main(["reproduce", "--rig", "sized", "--out", str(tmp_path), "--iterations", "1"]) == 0
    table = pd.read_csv(tmp_path / "table1.csv")
    assert table["rms_error_um"].iloc[1] < table["rms_error_um"].iloc[0]


def test_a_cell_of_the_seed_study_reproduces_its_file():
    """Chapter 8 reads data/seed_study.csv (`python -m ehlib study seeds`); one cell rerun here."""
    import pandas as pd
    from ehlib.studies import jobs, kinds
    from ehlib.files.csv_tables import DATA_DIR
    from tests.claims import compare_rows

    stored = pd.read_csv(DATA_DIR / "seed_study.csv")
    seed = kinds.SEEDS[3]
    cell = stored[(stored.design == "learning") & (stored.seed == seed)].reset_index(drop=True)
    fresh = jobs.seed_job(("learning", seed)).round(4)
    assert len(cell) == len(fresh) == 1 + kinds.ITERATIONS
    fresh["verdict"] = fresh["verdict"].replace("", np.nan)
    problems = compare_rows("seed_study.csv", cell, fresh,
                            ["max_error_um", "rms_error_um", "nonrepeatable_rms_um",
                             "candidate_max_um", "candidate_rms_um", "verdict"])
    assert not problems, "\n".join(problems)


def test_the_seed_study_covers_its_jobs():
    import pandas as pd
    from ehlib.studies import kinds
    from ehlib.files.csv_tables import DATA_DIR

    stored = pd.read_csv(DATA_DIR / "seed_study.csv")
    cells = set(kinds.seed_jobs())
    assert set(zip(stored.design, stored.seed)) == cells
    assert len(stored) == len(cells) * (1 + kinds.ITERATIONS)


def test_a_judged_cell_of_the_open_choices_study_reproduces_its_file():
    """Chapter 7 and the ledger read data/open_choices.csv (`python -m ehlib study
    open-choices`); one judged cell (m = 1, the choice the answer quotes) rerun here, and its
    recorded `--set` list is the one that gives it."""
    import pandas as pd
    from ehlib.experiments import designs
    from ehlib.files.csv_tables import DATA_DIR
    from ehlib.studies import jobs, kinds
    from tests.claims import compare_rows

    stored = pd.read_csv(DATA_DIR / "open_choices.csv", keep_default_na=False, na_values=[""])
    key = ("judge", "m=1", "output", "as-built", kinds.SEEDS[2])
    cell = stored[(stored.seeds == key[0]) & (stored.choice == key[1])
                  & (stored.scheduling == key[2]) & (stored.rig == key[3])
                  & (stored.seed == key[4])].reset_index(drop=True)
    fresh = jobs.open_choice_job(key).round(4)
    assert len(cell) == len(fresh) == 1 + kinds.ITERATIONS
    said = " ".join(f"--set {s}" for s in designs.settings_text(kinds.OPEN_CHOICES["m=1"]))
    assert set(cell.settings) == {said} == {"--set nb=1"}
    fresh["verdict"] = fresh["verdict"].replace("", np.nan)
    problems = compare_rows("open_choices.csv", cell, fresh,
                            ["max_error_um", "rms_error_um", "candidate_rms_um", "verdict",
                             "dc_learning_gain", "b_ratio"])
    assert not problems, "\n".join(problems)


def test_a_cell_of_the_mechanism_study_reproduces_its_file():
    """Chapter 7's mechanism table reads data/mechanism.csv; one rig and seed rerun here."""
    import pandas as pd
    from ehlib.files.csv_tables import DATA_DIR
    from ehlib.studies import jobs, kinds

    stored = pd.read_csv(DATA_DIR / "mechanism.csv")
    seed = kinds.SEEDS[1]
    cell = stored[(stored.rig == "sized") & (stored.seed == seed)].reset_index(drop=True)
    fresh = jobs.mechanism_job(("sized", seed)).reset_index(drop=True)
    assert len(cell) == len(fresh) > 0
    # the no-Q loop's fixed point leaves nothing: its share, about 1e-12, is rounding (the
    # study's workers run one BLAS thread, this process more), zero to within 1e-9; a lifted
    # radius (the largest eigenvalue of a non-normal one-period operator) moves by up to 1e-4
    # between BLAS kernel sets (Prescott's: 0.98809 against 0.98816, m = 4, input-scheduled),
    # and the fixed point, solved where that radius is near 1, by up to 0.3% (Prescott's:
    # 11.640 against 11.666)
    for column, rtol in (("dc_learning_gain", 1e-5), ("b_ratio", 1e-5), ("radius", 1e-3),
                         ("fixed_point_share", 5e-3)):
        np.testing.assert_allclose(fresh[column], cell[column], rtol=rtol, atol=1e-9,
                                   err_msg=column)
