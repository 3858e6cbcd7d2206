"""Batch execution of runs on any concurrent.futures.Executor (icelab.batch.runner).

Kept import-light on purpose: pool workers import icelab.batch.worker before they limit BLAS threads.
"""
