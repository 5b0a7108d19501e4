"""Imported by a local cluster's workers at their start (Dask's worker preload) when Dask's own lines are kept out
(engine.DASK_LOGS): their `distributed` logger at warnings only, whatever the user's script configures."""

import logging


def dask_setup(worker=None):
    """Dask's preload hook: the worker's Dask lines at warnings only."""
    logging.getLogger("distributed").setLevel(logging.WARNING)


dask_setup()
