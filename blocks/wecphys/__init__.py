"""Physics of the power buoy, in plain Python (standard library only).

Nothing here knows about FMI: the FMUs, the tests and the reference
simulations share these functions. SI units throughout.
"""
