"""Kinematic chains: the chain files, their derivation (Denavit-Hartenberg, Jacobians, Euler-Lagrange) and the
generated dynamics modules."""
