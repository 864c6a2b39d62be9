"""Studies over seeds, rig variants and designs: what each is, its jobs, the run folder that
keeps every finished job, the Dask engine and the computational environment."""

__all__ = ["kinds", "jobs", "runs", "engine", "environment", "rig_facts"]
