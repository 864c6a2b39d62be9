"""The degree m of B in service: what ``fit --order auto --delay auto`` gives on the follower
(:mod:`ehlib.report.follower`, the tests' machine in service) with m taken as n (the default),
with m = 1 (``--nb 1``, what chapter 7 found decides the paper's design), and with m chosen by
the prediction rule with n and d (``--nb auto``). At each speed: the structure chosen, the
design's largest radius and whether it is accepted, and the plugged-in controller against the
machine's own (RMS error of the true position over the last 10 of 40 revolutions, seed 5).
Prints a table; writes nothing but a temporary folder. About five minutes:
``.venv/bin/python scripts/degree_of_b_in_service.py``."""
import tempfile
import pathlib
import warnings

import pandas as pd

from ehlib.cli import commands
from ehlib.report import follower as fw

SPEEDS = (5.0, 7.0, 9.0)
SETTINGS = {"n (default)": None, "1": 1, "auto": "auto"}


def main():
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        fw.write_reference(folder / "lift.csv")
        for k, v in enumerate(SPEEDS):
            for log, seed in (("a", 1 + 10 * k), ("b", 2 + 10 * k)):
                fw.write_plug_in_log(folder / f"log{v:g}{log}.csv", *fw.plug_in_log(60, v, seed))
            for name, nb in SETTINGS.items():
                fitted = {}
                for log in "ab":
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        fitted[log] = commands.fit(
                            folder / f"log{v:g}{log}.csv", fw.N, "auto", "auto",
                            folder / f"m{v:g}{log}.json", nb=nb, window=5, dt=1.0 / (v * fw.N))
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    done = commands.design(fitted["a"].path, folder / "lift.csv",
                                           folder / f"c{v:g}.json", plant=fitted["b"].path)
                c = fitted["a"].choice
                row = {"speed": v, "nb": name, "order": c.order, "degree of B": c.nb,
                       "delay": c.delay, "largest radius": max(r.value for r in done.radii),
                       "accepted": done.accepted}
                if done.accepted:
                    row.update(fw.against_own(done.path, v))
                rows.append(row)
                print(pd.DataFrame([row]).to_string(index=False, header=len(rows) == 1),
                      flush=True)
    table = pd.DataFrame(rows)
    table["ratio"] = table["plugged in (µm)"] / table["own controller (µm)"]
    print()
    print(table.to_string(index=False, float_format=lambda x: f"{x:.4g}"))


if __name__ == "__main__":
    main()
