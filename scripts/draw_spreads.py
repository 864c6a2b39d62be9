"""Write tests/draw_spreads.csv: how far each number the book shows as one draw (a cell tagged
``draw``) may move under the rounding perturbation, from the seed study's spread of the figure it
is a draw of (``data/seed_study.csv``, the ledger's seeds).

Each row names its source (``file: query: column``) and its reason; ``tests/test_claims.py``
checks that its tolerance covers half the range of that source over the seeds. A quantity in µm
gets an absolute tolerance (half the source's range, +5%); a radius or a table column of one
scaling a relative one (half the range over the median, +5%). Where the seed study keeps no
figure of the quantity itself (the offline simulation's error on the design's own model, the
feedforward's peak, the maximum at each scaling) the nearest figure stands for it, and its reason
says "a proxy". Run it after the seed study is regenerated:

    python scripts/draw_spreads.py
"""
import csv
import io
import math
import pathlib

import pandas as pd
ROOT = pathlib.Path(__file__).resolve().parents[1]
D = str(ROOT / "data") + "/"
seed = pd.read_csv(D + "seed_study.csv", keep_default_na=False, na_values=[""])

def vals(query, column):
    v = seed.query(query)[column].dropna()
    v = v[v.apply(lambda x: math.isfinite(x))]
    assert len(v) >= 10, (query, column, len(v))
    return v

def rel_row(nb, pattern, query, column, reason):
    v = vals(query, column)
    half, med = (v.max() - v.min()) / 2, abs(v.median())
    rel = math.ceil(half / med * 1.05 * 100) / 100
    return [nb, pattern, "0", f"{rel:g}", f"seed_study.csv: {query}: {column}", reason]

def abs_row(nb, pattern, query, column, reason):
    v = vals(query, column)
    half = (v.max() - v.min()) / 2
    a = math.ceil(half * 1.05 * 10) / 10
    return [nb, pattern, f"{a:g}", "0", f"seed_study.csv: {query}: {column}", reason]

q = lambda design, stage: f"design == '{design}' & stage == '{stage}'"
I1, I2 = "iteration 1", "iteration 2"
rows = []
F, M, S = "06-first-iteration", "06-modified-method", "07-second-iteration"
# lifted radii on the validation model: unstable ones, over orders of magnitude from seed to seed
for nb, key, design, stage in ((F, "in1", "paper-input", I1), (F, "out1", "paper-output", I1),
                               (S, "in2", "paper-input", I2), (S, "out2", "paper-output", I2)):
    for pat in (f"{key}_rho_val", f"{key}_val_said"):
        rows.append(rel_row(nb, pat, q(design, stage), "validation_spectral_radius",
                            "one draw's lifted radius on the validation model"))
rows.append(rel_row(F, "val_plant_radius", q("paper-input", I1), "validation_plant_radius",
                    "one draw's validation model, its own radius"))
rows.append(rel_row(S, "in2_val_plant", q("paper-input", I2), "validation_plant_radius",
                    "one draw's validation model, its own radius"))
rows.append(rel_row(F, "on the validation model", q("paper-input", I1), "validation_spectral_radius",
                    "one draw's lifted radius on the validation model (the table's column)"))
# the acceptance sentence: its change and noise margin, in µm
for nb, key, design, stage in ((F, "in1", "paper-input", I1), (F, "out1", "paper-output", I1),
                               (M, "mod1", "modified-structure", I1),
                               (S, "in2", "paper-input", I2), (S, "out2", "paper-output", I2),
                               (S, "mod2", "modified-structure", I2)):
    rows.append(abs_row(nb, f"{key}_outcome", q(design, stage), "candidate_rms_um",
                        "one draw's acceptance sentence: the result's RMS change and the noise "
                        "margin move within the seeds' range of the result's RMS (µm)"))
# one draw's results, µm
for nb, key, design, stage in ((F, "in1", "paper-input", I1), (F, "out1", "paper-output", I1),
                               (S, "in2", "paper-input", I2), (S, "out2", "paper-output", I2),
                               (M, "mod1", "modified-structure", I1)):
    for f in ("max", "rms"):
        rows.append(abs_row(nb, f"{key}_cand_{f}", q(design, stage), f"candidate_{f}_um",
                            "one draw's result"))
for key, design in (("in", "paper-input"), ("out", "paper-output"),
                    ("modified", "modified-structure"), ("headline", "learning")):
    for k, stage in ((1, I1), (2, I2)):
        for f in ("max", "rms"):
            rows.append(abs_row(S, f"{key}_res_{k}_{f}", q(design, stage), f"candidate_{f}_um",
                                "one draw's Table 1 result"))
            rows.append(abs_row(S, f"{key}_t1_{k}_{f}", q(design, stage), f"{f}_error_um",
                                "one draw's Table 1: the nominal in force"))
# Table 1's columns (every row of one design: the largest spread, its results' maximum)
for label, design in (("the paper's design, input-scheduled", "paper-input"),
                      ("the paper's design, output-scheduled", "paper-output"),
                      ("modified method", "modified-structure"), ("the headline design", "learning")):
    rows.append(abs_row(S, label, f"design == '{design}' & stage != 'nominal'", "candidate_max_um",
                        "one draw's Table 1 column: its cells' max and RMS move within the "
                        "seeds' range of the results' maximum"))
# the scaled runs of an iteration (the paper-input design: ch. 6 its first, ch. 7 its second)
for nb, stage in ((F, I1), (S, I2)):
    qq = q("paper-input", stage)
    def worst(prefix):
        best = None
        for s in (25, 50, 75, 100):
            v = vals(qq, f"{prefix}_s{s}_um")
            r = (v.max() - v.min()) / 2 / abs(v.median())
            if best is None or r > best[0]:
                best = (r, f"{prefix}_s{s}_um")
        return best[1]
    p, r_ = worst("prms"), worst("rms")
    rows.append(rel_row(nb, "perturbed RMS, rig (µm)", qq, p,
                        "one draw's perturbed RMS at each scaling (the scaling whose spread over the seeds is widest)"))
    rows.append(rel_row(nb, "perturbed RMS, model (µm)", qq, p,
                        "one draw's offline simulation on its own identified model; the seed study keeps the rig's perturbed RMS, the nearest figure (a proxy)"))
    rows.append(rel_row(nb, "full-reference RMS, rig (µm)", qq, r_,
                        "one draw's full-reference RMS at each scaling (the widest scaling)"))
    rows.append(rel_row(nb, "full-reference max, rig (µm)", qq, "candidate_max_um",
                        "one draw's full-reference maximum at each scaling; the seed study keeps the best scaling's (a proxy)"))
    rows.append(rel_row(nb, "feedforward peak (µm)", qq, p,
                        "one draw's feedforward, designed on its identified model; the seed study keeps no feedforward, the perturbed RMS it gives is the nearest figure (a proxy)"))
for k, stage in ((1, I1), (2, I2)):
    qq = q("paper-input", stage)
    rows.append(abs_row(S, f"fig9_rise_perturbed_{k}", qq, "prms_s100_um",
                        "one draw's rise of the perturbed RMS from 25% to 100%, within the seeds' range of the 100% figure (µm)"))
    rows.append(abs_row(S, f"fig9_rise_simulated_{k}", qq, "prms_s100_um",
                        "one draw's rise on its own model; the seed study keeps the rig's 100% figure, the nearest (a proxy, µm)"))
rows.append(rel_row("05-periodic-repetitive-control", "spectral radius", q("paper-output", I1),
                    "spectral_radius", "one draw's lifted radius of the first iteration's "
                    "design on its own model (the table's column)"))
rows.append(abs_row(M, "criterion (µm)", q("modified-structure", I1), "criterion_um",
                    "one draw's structure criterion (the table's column)"))
out = io.StringIO()
w = csv.writer(out, lineterminator="\n")
w.writerow(["notebook", "quantity", "absolute", "relative", "source", "reason"])
for r in rows:
    w.writerow(r)
(ROOT / "tests" / "draw_spreads.csv").write_text(out.getvalue())
print(f"wrote tests/draw_spreads.csv: {len(rows)} rows")
