"""Studies of many runs on Dask: sweeps, power matrices, the annual energy, PTO optimization, the paper's
reproduction."""
