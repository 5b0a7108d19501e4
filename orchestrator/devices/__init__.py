"""Devices: several BEM bodies on a kinematic chain (the device files, their geometry, BEM data, kinematics and
generated models)."""
