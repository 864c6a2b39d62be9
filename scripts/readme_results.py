"""The README's "Results at a glance", written from the committed data: the answer to "does the
paper reproduce?" (:func:`ehlib.report.answer.answer_text`) and its table of what each design
did and what was kept on each rig (:func:`ehlib.report.answer.answer_table`), the ledger's two
verdicts for the main designs, Table 1 for the seed the book shows beside the medians over the
seeds, and what the modified method changes. It replaces the text between the README's two result markers; ``tests/test_readme.py``
fails when the README's section is not what this script writes from the committed data.

Run after the studies and the ledger: ``python scripts/readme_results.py``
"""
import pathlib
import sys

from ehlib.experiments import designs
from ehlib.report import answer, ledger, paper, summaries, tables
from ehlib.studies.kinds import SHOWN_SEED

ROOT = pathlib.Path(__file__).resolve().parents[1]
BEGIN = "<!-- results: begin (scripts/readme_results.py writes this section) -->"
END = "<!-- results: end -->"
#: The README's columns: the designs as the book names them.
DESIGNS = {"paper-output": "paper's design, output-scheduled",
           "paper-input": "paper's design, input-scheduled",
           "modified-structure": "modified method", "learning": "headline design"}
#: The size verdicts' marks in the table.
MARKS = {"matches the paper": "=", "above the paper's value": "▲",
         "below the paper's value": "▼", "not comparable": ""}


def _pair(a, b):
    return f"{a:.0f} / {b:.0f}"


def verdict_table(claims):
    """The ledger's direction and size mark for each claim of a design's iterations and the
    ablations, one column per design of :data:`DESIGNS` (as-built rig)."""
    direction = tables.verdict_matrix(claims, DESIGNS)
    size = tables.verdict_matrix(claims, DESIGNS, column="size")
    rows = ["| claim | " + " | ".join(DESIGNS.values()) + " |",
            "|---|" + "---|" * len(DESIGNS)]
    for claim in direction.index:
        cells = [d if d == tables.DASH else f"{d} {MARKS[s]}".strip()
                 for d, s in zip(direction.loc[claim], size.loc[claim])]
        rows.append(f"| {claim} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def markdown_table(frame):
    """A text DataFrame as a Markdown table, its index as the first column."""
    rows = ["| | " + " | ".join(frame.columns) + " |", "|---|" + "---|" * len(frame.columns)]
    rows += [f"| {i} | " + " | ".join(frame.loc[i]) + " |" for i in frame.index]
    return "\n".join(rows)


def table1(study):
    """Table 1: the paper's numbers, then per design the shown seed's (the book's chapters 6-7)
    and the median over the seeds of the nominal in force after each stage, max / RMS µm."""
    cases = {"nominal": "nominal 11.4", "iteration 1": "after 1st", "iteration 2": "after 2nd"}
    rows = ["| stage | paper | " + " | ".join(f"{n}: seed {SHOWN_SEED}; median"
                                              for n in DESIGNS.values())
            + " |", "|---|---|" + "---|" * len(DESIGNS)]
    for stage, case in cases.items():
        cells = [_pair(paper.value("max_error", case), paper.value("rms_error", case))]
        for design in DESIGNS:
            g = study[(study.design == design) & (study.stage == stage)]
            zero = g[g.seed == SHOWN_SEED].iloc[0]
            cells.append(f"{_pair(zero.max_error_um, zero.rms_error_um)}; "
                         f"{_pair(g.max_error_um.median(), g.rms_error_um.median())}")
        rows.append(f"| {tables.stage_label(stage)} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def rounding_said(claims, study):
    """What a last bit of rounding moves, from the studies run under the perturbation
    (:func:`ehlib.report.summaries.rounding_reach`) and the ledger's ``rounding`` column."""
    if (ledger.named(claims).rounding == "not run").any():
        return "The studies under the rounding perturbation have not been run for every row."
    reach = summaries.rounding_reach(study, summaries.read("seed_study_perturbed"))
    a = reach.loc["acceptance"]
    moved = int((claims.rounding == "moves").sum())
    ran = int((claims.rounding != "not run").sum())
    return (f"**A last bit of rounding.** Every study is run again with every elementary "
            f"function's result moved by one unit in the last place "
            f"(`EHLIB_ROUNDING=perturbed`): each seed is then another draw of the rig's noise. "
            f"It changed {int(a.moved)} of the seed study's {int(a.made)} acceptance decisions "
            f"({int(a.near)} of them within the noise of their threshold) and the RMS error in "
            f"force by a median of {100 * a.rms_moved_median:.2g}%; {moved} of the {ran} ledger "
            f"rows run under it change a verdict, and the book says each of those as not "
            f"decided.")


def section():
    """The README's results section, from the committed data (without its markers)."""
    claims, study = ledger.load(), summaries.read("seed_study")
    seeds = int(ledger.named(claims).seeds.min())
    changes = "\n".join(f"- {c}" for c in designs.MODIFIED)
    said = answer.answer_text(claims, summaries.read("mechanism"))
    return f"""**Does the paper reproduce?** {said}

What each design did and what was kept, rig by rig: the first iteration's result over the nominal
it started from, measured afresh, then the error in force after two iterations over the
baseline's (RMS, medians over {seeds} seeds; below 1 is better), marked *holds* where the
ledger finds what was kept an improvement, *in part* where it does on fewer than 90% of the
seeds, and *moves under rounding* where another last bit of rounding changes that verdict (not
decided). The acceptance test that decides what is kept is ours, not the paper's. m is the degree
of B in eq. (8), which the paper leaves open; the book's design as written uses m = 18 (chapter
"When the paper's design works").

{markdown_table(answer.answer_table(claims))}

{rounding_said(claims, study)}

**How each claim is judged.** Every claim of the paper is tested over {seeds} seeds of the
simulated rig by a criterion on a per-seed quantity, kept with every revision and its reason in
`data/criteria.csv`. The criteria were first written with the ledger, after the seed and variant
studies had been run and committed; in review they were {tables.revisions_said()}, while the
studies were run again for the renamed designs.
Each row of `data/claims.csv` (`ehlib.report.ledger`, `scripts/claims.py`, the book's *Claims
ledger*) has two verdicts. The *direction*, decided by the distribution-free 95% interval of the
median over the seeds: *holds* (the interval on the claim's side, the claim counting on at least
90% of the seeds), *holds in part* (on fewer), *does not hold*, *undecided* (the interval across
the threshold), *no material effect* (within 5% of it), *not applicable* (the claim's premise fails
on most seeds) or *not testable here* (the rig lacks the claim's cause). The *size*: the paper's
one run against our single runs, = (within the range of our seeds), ▲ (every seed's quantity
above the paper's; for an error ratio, a smaller improvement) or ▼ (every seed's below). On the
as-built rig:

{verdict_table(claims)}

Table 1 (maximum / RMS tracking error of a revolution on the full 11.4 mm reference, µm; the
book's Sections 6 and 7): the nominal in force after each stage, for seed {SHOWN_SEED} (the book's
chapters, one draw of the rig's noise) and the median over the {seeds} seeds. The first row is the baseline, the time-invariant design
of Section 3 with its repetitive controller running (the paper's "nominal response"):

{table1(study)}

The modified method (`--design modified-structure`) is not the paper's design. It keeps the
paper's periodic models, eq. (15), the feedforward and the scalings, and changes this:

{changes}"""


def main():
    path = ROOT / "README.md"
    text = path.read_text()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{path}: no result markers ({BEGIN} ... {END})")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    path.write_text(f"{head}{BEGIN}\n{section()}\n{END}{tail}")
    print(f"wrote the results section of {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
