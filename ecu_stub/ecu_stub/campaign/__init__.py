"""Campaigns: the file and its runs (spec), the fan-out on Dask (fan_out), one run on a worker
(run), the table, JUnit and plot (results)."""
