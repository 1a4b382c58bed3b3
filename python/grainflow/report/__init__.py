"""Reports of finished runs: plots and a Markdown summary of any run (``run_report``) and the column-collapse
analysis against the measurements (``collapse_report``)."""

from grainflow.report.run_report import read_timeseries, write_run_report

__all__ = ["read_timeseries", "write_run_report"]
