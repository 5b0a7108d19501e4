"""The C target: C co-simulation FMUs generated from the same block descriptions as the Python FMUs."""
