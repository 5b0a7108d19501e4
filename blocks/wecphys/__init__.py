"""Physics of the power buoy, in plain Python (standard library only; moordyn_lines wraps the moordyn package,
imported when a MoorDyn FMU starts, and elevation reads a .mat record through scipy).

Nothing here knows about FMI: the FMUs, the tests and the reference
simulations share these functions. SI units throughout.
"""
