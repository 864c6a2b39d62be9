"""The log of the chapter "Your own periodic system": data/periodic_example_log.csv.

The varying-stiffness resonance of :mod:`ehlib.examples`, excited by uniform white noise and
logged with equation noise (:data:`ehlib.examples.LOG`), written as a user's machine would log it:
a header ``input,output``, SI units, whole periods, the first sample at point 0.

Run: ``python scripts/periodic_example_log.py``
"""

from ehlib import examples
from ehlib.params import DATA_DIR

PATH = DATA_DIR / "periodic_example_log.csv"


def main():
    true = examples.varying_stiffness_model(period=examples.LOG_FIT["period"])
    u, y = examples.simulated_log(true, **examples.LOG)
    rows = ["input,output"] + [f"{a!r},{b!r}" for a, b in zip(u.tolist(), y.tolist())]
    PATH.write_text("\n".join(rows) + "\n")
    print(f"wrote {PATH.name}: {u.size} samples, {u.size // true.period} periods")


if __name__ == "__main__":
    main()
