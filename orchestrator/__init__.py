"""Fixed-step co-simulation master for power-buoy FMUs, and its tools."""
__version__ = "0.1.0"
