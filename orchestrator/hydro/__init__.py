"""Hydrodynamics: body files, the BEM solve (Capytaine), radiation memory, and the data the hydro FMUs carry."""
