"""The most power bodies can absorb from the sea a system's wave FMUs make: a run whose mean power exceeds it has
diverged (a coupling too stiff for its step, an unstable PTO), however finite its numbers.

Per frequency a body oscillating in heave, surge and pitch absorbs at most 3 lambda / (2 pi) of the wave's energy
flux (Budal and Falnes; Falnes, Ocean Waves and Oscillating Systems, 2002, ch. 6). In deep water that is
3 rho g^3 S(f) / (16 pi^3 f^3) per Hz: P_max = 3 rho g^3 m_-3 / (16 pi^3), m_-3 the spectrum's moment of f^-3 [m^2 s^3]
(a regular wave of height H and period T: H^2 T^3 / 8). Finite depth raises the bound by at most DEPTH_FACTOR, taken
at any depth; a wave FMU that drives several bodies (a device's) allows that many times as much.
"""

from __future__ import annotations

import math

#: the sup over kh of (1 + 2 kh / sinh 2kh) tanh^2 kh (at kh = 1.72): finite depth's bound over deep water's
DEPTH_FACTOR = 1.074
#: MHKiT's sea water where a wave FMU declares none [kg/m3, m/s2]
DEFAULT_DENSITY, DEFAULT_GRAVITY = 1025.0, 9.80665


def capture_length_limit(f, S, g: float) -> float:
    """The largest capture length [m] of one body in the sea of spectrum S(f) [m^2/Hz] at f [Hz], deep water:
    3 g / (4 pi^2) m_-3 / m_-1."""
    from orchestrator.blocks.wecphys.seastate import moment

    return 3.0 * g / (4.0 * math.pi**2) * moment(list(f), list(S), -3) / moment(list(f), list(S), -1)


def absorbable_power(m_minus3: float, rho: float, g: float, bodies: int = 1) -> float:
    """The most power [W] `bodies` bodies absorb from a sea of moment m_-3 [m^2 s^3], at any depth."""
    return DEPTH_FACTOR * max(1, bodies) * 3.0 * rho * g**3 * m_minus3 / (16.0 * math.pi**3)


def spectrum_grid(Tp: float, points: int = 8000) -> list[float]:
    """Frequencies [Hz] from 0.02 to 20 times the peak frequency: the spectra's moments on them."""
    fp = 1.0 / Tp
    return [fp * (0.02 + 19.98 * k / (points - 1)) for k in range(points)]


def _moment_minus3(comp) -> float | None:
    """m_-3 [m^2 s^3] of a wave component's sea (H, T: regular; Hs, Tp, gamma, spectrum: JONSWAP or
    Pierson-Moskowitz), or None for a sea this cannot tell (a measured spectrum, an elevation record)."""
    from orchestrator.blocks.wecphys.seastate import jonswap, moment, pierson_moskowitz

    v = comp.variables

    def value(name):
        return comp.start.get(name, v[name].start)

    try:
        if {"H", "T"} <= set(v) and "Tp" not in v:
            return float(value("H")) ** 2 * float(value("T")) ** 3 / 8.0
        if {"Hs", "Tp", "gamma", "spectrum"} <= set(v):
            kind = str(value("spectrum"))
            Hs, Tp, gamma = float(value("Hs")), float(value("Tp")), float(value("gamma"))
            f = spectrum_grid(Tp)
            if kind == "jonswap":
                S = [jonswap(x, Hs, Tp, gamma) for x in f]
            elif kind == "pierson-moskowitz":
                S = [pierson_moskowitz(x, Hs, Tp) for x in f]
            else:
                return None
            return moment(f, S, -3)
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        return None
    return None


def system_absorption_limit(components, annotation) -> float | None:
    """The most power [W] the bodies of a system can absorb from the seas of its wave components (our wave FMUs:
    RegularWave, IrregularWave), or None when it has none or one whose sea this cannot bound. annotation(comp,
    tag): the FMU's annotation attributes (its Water: density, gravity, bodies)."""
    total, found = 0.0, False
    for comp in components.values():
        names = set(comp.variables)
        if not ({"H", "T"} <= names or {"Hs", "Tp"} <= names) or not any(n.startswith("F_exc") for n in names):
            continue
        m = _moment_minus3(comp)
        if m is None or not math.isfinite(m):
            return None
        water = annotation(comp, "Water") or {}
        try:
            rho = float(water.get("density", DEFAULT_DENSITY))
            g = float(water.get("gravity", DEFAULT_GRAVITY))
            bodies = int(float(water.get("bodies", 1)))
        except ValueError:
            return None
        total += absorbable_power(m, rho, g, bodies)
        found = True
    return total if found else None
