"""Small helpers shared by the tests."""
import numpy as np


def read_csv(path):
    """results.csv as {column name without unit: numpy array}, skipping comment lines."""
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    header = lines[0].strip().split(",")
    data = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    return {h.split(" [")[0]: data[:, i] for i, h in enumerate(header)}, header


def simulate(fmu, stop_time, step_size, start_values=None, inputs=None, outputs=None):
    """fmpy simulation of one FMU with constant inputs {name: value}; returns a structured array."""
    from fmpy import simulate_fmu
    signal = None
    if inputs:
        names = list(inputs)
        signal = np.array([(0.0, *[inputs[n] for n in names]), (stop_time, *[inputs[n] for n in names])],
                          dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    return simulate_fmu(str(fmu), stop_time=stop_time, step_size=step_size, output_interval=step_size,
                        start_values=start_values or {}, input=signal, output=outputs)
