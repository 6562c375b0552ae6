"""Batch runs: a sweep of one problem over axes of ``--set`` overrides, run on an executor.

``spec`` reads the sweep file and expands its runs, ``naming`` names their folders, ``plan``
validates every run's problem before any starts, ``worker`` solves one run wherever it is
sent, ``executors`` gives the serial, process-pool and Dask executors behind
`concurrent.futures.Executor`, ``manifest`` writes and reads runs.csv, sweep.json and each
run's run.json, ``sweep`` drives a sweep (resume, shards, interruption) and ``merge`` joins
shards. Nothing here imports numpy at import time, so a worker can cap its BLAS threads
before numpy loads.
"""
