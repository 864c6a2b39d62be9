"""A designed controller as a real-time target runs it: the Python runtime and the export to
integer tables, JSON, CSV and C99 (the same arithmetic, term by term)."""

__all__ = ["runtime", "export"]
