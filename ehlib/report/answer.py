"""The answer to "does the paper reproduce?", from the claims ledger: what a design did beside
what our gate kept, rig by rig (:func:`did_and_kept`, :func:`works_on`), as the README's table
(:func:`answer_table`) and in plain sentences (:func:`answer_text`)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import ledger
from .open_choices import mechanism_table
from .prose import ratio_words
from .tables import DASH


def did_and_kept(claims, designs=("paper-output", "paper-input"), rigs=None, change=""):
    """What a design did and what our gate kept, rig by rig, from the claims ledger
    (:func:`ehlib.report.ledger.read`): one row per design and rig, the medians over the
    ledger's seeds of the first and the second iteration's result over the fresh measurement of
    its nominal (``did_1``, ``did_2``: the claims ``iteration-1-improves`` and
    ``iteration-2-improves``, no rule of ours acting on them) and of the nominal in force after
    two iterations over the baseline (``kept``: ``two-iterations-improve``, what our acceptance
    test let through), with the direction verdicts of the first and the last (``did_1_said``,
    ``kept_said``) and the paper's values (``paper_did_1``, ``paper_kept``). ``change``: an open
    choice judged on the ledger's seeds ("" the design as written); a figure the ledger does not
    have for it is NaN. ``rigs``: every rig the ledger has, in its order, when None."""
    t = claims[claims.change.fillna("") == change] if "change" in claims else claims
    t = t[t.design.isin(list(designs))]
    if t.empty:
        raise ValueError(f"claims: no ledger rows of {list(designs)} with change {change!r}")
    rigs = list(dict.fromkeys(t.rig)) if rigs is None else list(rigs)
    ids = {"did_1": "iteration-1-improves", "did_2": "iteration-2-improves",
           "kept": "two-iterations-improve"}
    rows = []
    for design in designs:
        for rig in rigs:
            mine = t[(t.design == design) & (t.rig == rig)].set_index("claim")
            if mine.empty:
                continue
            row = {"design": design, "rig": rig}
            for key, claim in ids.items():
                row[key] = float(mine.loc[claim, "median"]) if claim in mine.index else np.nan
            row["did_1_said"] = _decided(mine, ids["did_1"])
            row["kept_said"] = _decided(mine, ids["kept"])
            rows.append(row)
    out = pd.DataFrame(rows)
    out["paper_did_1"] = ledger.CLAIMS[ids["did_1"]].paper
    out["paper_kept"] = ledger.CLAIMS[ids["kept"]].paper
    return out


#: What :func:`did_and_kept` says of a verdict that a last bit of rounding moves
#: (``rounding`` "moves" in the ledger): not a finding, so never "holds".
MOVES = "moves under rounding"


def _decided(rows, claim):
    """The direction of ``claim`` in a design's ledger ``rows`` (indexed by claim), or
    :data:`MOVES` where the rounding perturbation moves its verdicts."""
    if claim not in rows.index:
        return ""
    if "rounding" in rows and rows.rounding.get(claim) == "moves":
        return MOVES
    return rows.direction.get(claim, "")


def works_on(table, design, value="kept", said="kept_said", ok=("holds",)):
    """The rigs of :func:`did_and_kept`'s ``table`` on which ``design`` works: its ``said``
    verdict is one of ``ok``; a dict rig -> the median ``value``, in the table's order."""
    t = table[(table.design == design) & table[said].isin(list(ok))]
    return dict(zip(t.rig, t[value]))


#: The rows of the answer's table: (label, design, open choice judged on the ledger's seeds).
ANSWER_ROWS = (("the paper's design, output-scheduled", "paper-output", ""),
               ("the paper's design, input-scheduled", "paper-input", ""),
               ("the same with m = 1, output-scheduled", "paper-output", "m=1"),
               ("the same with m = 1, input-scheduled", "paper-input", "m=1"),
               ("modified method, beyond the paper", "modified-structure", ""),
               ("headline design, beyond the paper", "learning", ""))


#: How the answer's table marks the ledger's direction for what was kept.
KEPT_MARKS = {"holds": "holds", "holds in part": "in part", MOVES: "moves under rounding"}


def answer_table(claims, rows=ANSWER_ROWS):
    """The answer's table: one row a design (:data:`ANSWER_ROWS`), one column a rig, each cell
    "did / kept", the medians over the ledger's seeds of the first iteration's result over its
    fresh nominal and of the nominal in force after two iterations over the baseline
    (:func:`did_and_kept`), followed by the ledger's direction for what was kept where it holds
    or holds in part (:data:`KEPT_MARKS`); then the paper's own run, for the paper's design
    only (the paper ran nothing else). Text cells."""
    cells, rigs = {}, None
    paper = (f"{ledger.CLAIMS['iteration-1-improves'].paper:.2f} / "
             f"{ledger.CLAIMS['two-iterations-improve'].paper:.2f}")
    for label, design, change in rows:
        t = did_and_kept(claims, designs=(design,), change=change)
        rigs = rigs or list(t.rig)
        cells[label] = {r.rig: (f"{ratio_words(r.did_1)} / {ratio_words(r.kept)}"
                                + (f" {KEPT_MARKS[r.kept_said]}" if r.kept_said in KEPT_MARKS
                                   else ""))
                        for _, r in t.iterrows()}
        cells[label]["the paper's run"] = (paper if design.startswith("paper-") and not change
                                           else DASH)
    out = pd.DataFrame(cells).T.reindex(columns=[*rigs, "the paper's run"]).fillna(DASH)
    out.index.name = None
    return out


def answer_text(claims, mechanism):
    """The answer to "does the paper reproduce?", in plain sentences from the claims ledger and
    the mechanism study (``data/mechanism.csv``): what the paper's design as written did on the
    rig as built and what our gate kept, against the paper's numbers; on which rigs it works;
    the open choice that decides (the degree m of B, judged on the ledger's seeds) and the
    mechanism as measured on the exact linearisation; the rigs where no judged choice works.
    Every number and verdict word from the data; no parenthesis."""
    t = did_and_kept(claims)
    ab = t[t.rig == "as-built"].set_index("design")
    out_, in_ = ab.loc["paper-output"], ab.loc["paper-input"]
    n = int(ledger.named(claims).seeds.min())
    works = t[t.kept_said == "holds"]
    reproduces = {"paper-output", "paper-input"} & set(works[works.rig == "as-built"].design)
    m1 = did_and_kept(claims, change="m=1")
    m1_ab = m1[m1.rig == "as-built"].set_index("design")
    judged = ledger.of_choices(claims)
    judged = judged[judged.claim == "two-iterations-improve"]
    rigs = list(dict.fromkeys(t.rig))
    nowhere = [r for r in rigs if not ((judged.rig == r) & (judged.direction == "holds")).any()
               and r not in set(works.rig)]
    mech = mechanism_table(mechanism, m=18).set_index(["rig", "scheduling"])
    me = mech.loc[("as-built", "output")]
    worse = out_.did_1 > 1 and in_.did_1 > 1

    def pair(a, b):
        return f"{ratio_words(a)} and {ratio_words(b)}"

    def where(rows):
        return "; ".join(f"{r.rig}, {r.design.removeprefix('paper-')}-scheduled, "
                         f"{ratio_words(r.kept)} of the baseline" for _, r in rows.iterrows())

    paper_works = works[works.design.isin(["paper-output", "paper-input"])]
    return " ".join([
        ("The paper's design reproduces on our rig as built." if reproduces else
         "The paper's design as written does not reproduce on our rig as built."),
        f"Over {n} seeds its first result had {pair(out_.did_1, in_.did_1)} times the RMS error "
        f"of the nominal it started from, output- and input-scheduled: it made tracking "
        f"{'worse' if worse else 'no better'}, where the paper's first iteration left "
        f"{out_.paper_did_1:.2f}.",
        f"Our acceptance test, which the paper does not have, kept after two iterations "
        f"{pair(out_.kept, in_.kept)} of the baseline's RMS error; the paper reached "
        f"{out_.paper_kept:.2f}.",
        (f"On {len(set(paper_works.rig))} of our {len(rigs)} rigs the design as written keeps "
         f"an improvement: {where(paper_works)}." if len(paper_works) else
         f"It keeps an improvement on none of the {len(rigs)} rigs we simulate."),
        f"Of the choices the paper leaves open, the one that decides is the degree m of the "
        f"input polynomial B: with m = 1 instead of 18 the first result on the rig as built is "
        f"{pair(m1_ab.loc['paper-output', 'did_1'], m1_ab.loc['paper-input', 'did_1'])} and "
        f"what is kept {pair(m1_ab.loc['paper-output', 'kept'], m1_ab.loc['paper-input', 'kept'])}"
        f"; its second iteration then had {pair(m1_ab.loc['paper-output', 'did_2'], m1_ab.loc['paper-input', 'did_2'])}"
        f" times its nominal's error.",
        f"With m = 18 each point's model nearly cancels at low frequency, so one revolution of "
        f"the paper's controller removes {100 * me.dc_learning_gain:.2g}% of the error there; on "
        f"the rig's exact linearisation its fixed point leaves {me['share, scheduled']:.0f} "
        f"times the error it sets out to remove.",
        (f"No choice we judged works on the {' and '.join(nowhere)} rig"
         f"{'s' if len(nowhere) > 1 else ''}." if nowhere else ""),
    ]).strip()
