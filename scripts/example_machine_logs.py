"""The raw logs of chapter 11's walk: data/example_machine_run1.csv, _run2.csv and _lift.csv.

The machine of :class:`ehlib.report.known_answers.ExampleMachine` (a resonance whose stiffness varies along
the cycle, with a repeating load and equation noise) run with its nominal command plus white
excitation (:func:`ehlib.report.known_answers.raw_log`), logged as an engineer logs a machine: a header
``sample,input,output`` (the sample counting the points of the cycle, as an encoder index does),
SI units, whole periods from point 0; and the reference the controller is to track, one row a
point (``reference``).

Run: ``python scripts/example_machine_logs.py``
"""

from ehlib.report import known_answers
from ehlib.files.csv_tables import DATA_DIR


def main():
    N = known_answers.MACHINE["period"]
    for name, seed in known_answers.RAW_LOGS.items():
        u, y = known_answers.raw_log(seed)
        rows = ["sample,input,output"] + [f"{k % N},{a!r},{b!r}" for k, (a, b) in
                                          enumerate(zip(u.tolist(), y.tolist()))]
        path = DATA_DIR / f"example_machine_{name}"
        path.write_text("\n".join(rows) + "\n")
        print(f"wrote {path.name}: {u.size} samples, {u.size // N} periods")
    path = DATA_DIR / "example_machine_lift.csv"
    path.write_text("reference\n" + "\n".join(repr(v) for v in known_answers.lift().tolist()) + "\n")
    print(f"wrote {path.name}: {N} points")


if __name__ == "__main__":
    main()
