"""The studies behind the claims ledger, run again under the rounding perturbation: writes
``data/seed_study_perturbed.csv``, ``data/baseline_study_perturbed.csv``,
``data/variant_study_perturbed.csv`` and ``data/open_choices_perturbed.csv`` (of the open choices
judged on the ledger's seeds, the one the answer quotes, m = 1: the others' ledger rows say
"not run" in their ``rounding`` column; all of them would add about an hour on two cores).

Under ``EHLIB_ROUNDING=perturbed`` every result of ehlib's elementary functions moves by one ulp
on a fixed pattern (:mod:`ehlib._libm`): what another C library or another CPU would compute.
On this rig a last bit moves a seed's run onto another noise path, so each seed's numbers are
another draw; the ledger (:func:`ehlib.report.ledger.from_files`) judges every claim on both
sets of studies and says, in its ``rounding`` column, whether a verdict moves. The same study
commands as ``scripts/seed_study.py`` and ``scripts/variant_study.py`` (the same defaults),
each in a folder of its own under ``_build/studies/`` (a perturbed run never resumes an exact
one: the rounding is part of the study's fingerprint).

Run: ``python scripts/rounding_study.py [study options, e.g. --workers 2]``
"""
import os
import sys

from ehlib.cli.study import regenerate
from ehlib.files.csv_tables import DATA_DIR

#: kind -> (its file under the perturbation, the axes it is run with: the ledger's rows only)
KINDS = {"baseline": ("baseline_study_perturbed.csv", []),
         "seeds": ("seed_study_perturbed.csv", []),
         "variants": ("variant_study_perturbed.csv", []),
         "open-choices": ("open_choices_perturbed.csv", ["--choices", "none",
                                                         "--judge", "m=1"])}


def main(argv):
    if os.environ.get("EHLIB_ROUNDING", "exact") != "perturbed":
        # the rounding is read once, at import: run again in a process that has it
        import subprocess

        env = dict(os.environ, EHLIB_ROUNDING="perturbed")
        return subprocess.run([sys.executable, __file__, *argv], env=env).returncode
    for kind, (name, axes) in KINDS.items():
        out = DATA_DIR.parent / "_build" / "studies" / f"{kind}-perturbed"
        status = regenerate(kind, [*argv, *axes, "--out", str(out)], target=DATA_DIR / name)
        if status:
            return status
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
