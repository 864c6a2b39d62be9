"""Files of a periodic machine: one CSV reader for every table; logs, nominal files, model files
and controller files, each checked field by field, an error naming the file and the line."""

__all__ = ["csv_tables", "logs", "nominal_files", "model_files", "controller_files",
           "family_files"]
