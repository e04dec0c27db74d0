"""``rollover batch``: every test of a programme reprocessed on Dask distributed, one row each.

- `discover`: the tests in the inputs (records, bags, test folders, or a manifest).
- `task`: one test, on a worker: ingest → fit → the streaming estimator → the trip-speed check.
- `run`: the tests on a Dask cluster (a LocalCluster, or a running scheduler), the summary.
"""
