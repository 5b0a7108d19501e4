"""The co-simulation master: system files, FMU instances, the step loop (Python kernel and compiled loop),
recording, summaries, checkpoints."""
