"""The README's "Results at a glance", written from the committed data: the answer to "does the
paper reproduce?" (:func:`ehlib.report.summaries.answer_parts`), the ledger's two verdicts for the main
designs, Table 1 for seed 0 beside the medians over the seeds, and what the modified method
changes. It replaces the text between the README's two result markers; ``tests/test_readme.py``
fails when the README's section is not what this script writes from the committed data.

Run after the studies and the ledger: ``python scripts/readme_results.py``
"""
import pathlib
import sys

from ehlib.experiments import designs
from ehlib.report import ledger, paper, summaries, tables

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


def table1(study):
    """Table 1: the paper's numbers, then per design seed 0's (the book's chapters 6-7) and the
    median over the seeds of the nominal in force after each stage, max / RMS µm."""
    cases = {"nominal": "nominal 11.4", "iteration 1": "after 1st", "iteration 2": "after 2nd"}
    rows = ["| stage | paper | " + " | ".join(f"{n}: seed 0; median" for n in DESIGNS.values())
            + " |", "|---|---|" + "---|" * len(DESIGNS)]
    for stage, case in cases.items():
        cells = [_pair(paper.value("max_error", case), paper.value("rms_error", case))]
        for design in DESIGNS:
            g = study[(study.design == design) & (study.stage == stage)]
            zero = g[g.seed == 0].iloc[0]
            cells.append(f"{_pair(zero.max_error_um, zero.rms_error_um)}; "
                         f"{_pair(g.max_error_um.median(), g.rms_error_um.median())}")
        rows.append(f"| {tables.stage_label(stage)} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def section():
    """The README's results section, from the committed data (without its markers)."""
    claims, study = ledger.load(), summaries.read("seed_study")
    ladder, baseline = summaries.read("paper_diagnosis"), summaries.read("baseline_study")
    seeds = int(claims.seeds.min())
    changes = "\n".join(f"- {c}" for c in designs.MODIFIED)
    answer = "\n".join(f"- {part}" for part in summaries.answer_parts(claims, ladder, baseline))
    return f"""**Does the paper reproduce?**

{answer}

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
book's Sections 6 and 7): the nominal in force after each stage, for seed 0 (the book's chapters)
and the median over the {seeds} seeds. The first row is the baseline, the time-invariant design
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
