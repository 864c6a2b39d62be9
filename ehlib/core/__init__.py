"""The library core, for any periodic machine: identification, repetitive control, the lifted
stability test, learning and evaluation. It imports no rig, no files, no plots, no Dask."""

__all__ = ["checks", "fixed_point", "harmonics", "ident", "instrumental", "angle_domain",
           "nominal", "validation", "structure_by_prediction", "repetitive", "robustness",
           "learning", "lifted", "stability", "evaluation", "elementary"]
