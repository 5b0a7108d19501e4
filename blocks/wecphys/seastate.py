"""Sea states: wave spectra, measured spectra (NDBC), and the components of an irregular sea.

Standard library only (the wave FMUs carry it). Frequencies f in Hz and spectral densities S in
m^2/Hz, as the IEC and NDBC give them; angular frequencies omega in rad/s where it says so.
"""
import math
import random
from datetime import datetime

#: JONSWAP peak widths below and above the peak frequency (IEC TS 62600-2 ed. 2, Annex C.2)
SIGMA_LOW, SIGMA_HIGH = 0.07, 0.09


def pierson_moskowitz(f, Hs, Tp):
    """Pierson-Moskowitz spectral density S(f) [m^2/Hz] of significant height Hs [m], peak period Tp [s]."""
    if f <= 0.0:
        return 0.0
    b = 1.25 / Tp ** 4
    return b * (Hs / 2.0) ** 2 * f ** -5 * math.exp(-b * f ** -4)


def jonswap(f, Hs, Tp, gamma):
    """JONSWAP spectral density S(f) [m^2/Hz] (IEC TS 62600-2 ed. 2, Annex C.2): the Pierson-Moskowitz
    shape times gamma^r, normalized by 1 - 0.287 ln(gamma) so that Hm0 is close to Hs."""
    if f <= 0.0:
        return 0.0
    fp = 1.0 / Tp
    sigma = SIGMA_LOW if f <= fp else SIGMA_HIGH
    r = math.exp(-((f - fp) ** 2) / (2.0 * sigma ** 2 * fp ** 2))
    return (1.0 - 0.287 * math.log(gamma)) * pierson_moskowitz(f, Hs, Tp) * gamma ** r


def moment(freqs, density, n):
    """Spectral moment m_n = integral of f^n S(f) df (trapezoid over the given points)."""
    total = 0.0
    for k in range(len(freqs) - 1):
        f0, f1 = freqs[k], freqs[k + 1]
        total += 0.5 * (f1 - f0) * (f0 ** n * density[k] + f1 ** n * density[k + 1])
    return total


def read_ndbc_spectrum(path, when):
    """(frequencies [Hz], S [m^2/Hz]) of the record at time `when` ('YYYY-MM-DD HH:MM', UTC) of an NDBC
    spectral wave density file (swden: '#YY MM DD hh mm f1 f2 ...' then one row per record).
    ValueError 'path:line: ...' on a malformed file or row, or a time the file does not hold."""
    try:
        target = datetime.strptime(when.strip(), "%Y-%m-%d %H:%M")
    except ValueError:
        raise ValueError("%s: the time %r is not 'YYYY-MM-DD HH:MM'" % (path, when)) from None
    try:
        lines = open(path, encoding="ascii").read().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError("%s: cannot read the spectrum file (%s)" % (path, exc)) from None
    header = next((k for k, line in enumerate(lines) if line.strip()), -1)
    fields = lines[header].replace("#", " ").split() if header >= 0 else []
    if fields[:5] != ["YY", "MM", "DD", "hh", "mm"]:
        raise ValueError("%s:%d: not an NDBC spectral wave density file (the header is '#YY MM DD hh mm' and the "
                         "frequencies)" % (path, max(header, 0) + 1))
    try:
        freqs = [float(x) for x in fields[5:]]
    except ValueError:
        raise ValueError("%s:%d: the header's frequencies are not numbers" % (path, header + 1)) from None
    first = last = None
    for k, line in enumerate(lines[header + 1:], header + 2):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        parts = line.split()
        try:
            year, month, day, hour, minute = (int(x) for x in parts[:5])
            stamp = datetime(year, month, day, hour, minute)
            values = [float(x) for x in parts[5:]]
        except (ValueError, TypeError):
            raise ValueError("%s:%d: malformed row (expected the time YY MM DD hh mm and %d numbers)"
                             % (path, k, len(freqs))) from None
        if len(values) != len(freqs):
            raise ValueError("%s:%d: the row has %d values for %d frequencies" % (path, k, len(values), len(freqs)))
        first = first or stamp
        last = stamp
        if stamp == target:
            if any(v < 0.0 or v != v for v in values):
                raise ValueError("%s:%d: a spectral density is negative or missing" % (path, k))
            return freqs, values
    raise ValueError("%s: no record at %s (the file holds %s to %s)"
                     % (path, when, first.strftime("%Y-%m-%d %H:%M") if first else "none",
                        last.strftime("%Y-%m-%d %H:%M") if last else "none"))


def interpolate(x, xs, ys):
    """Linear interpolation of ys(xs) at x (xs increasing); 0 outside."""
    if x < xs[0] or x > xs[-1]:
        return 0.0
    lo, hi = 0, len(xs) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    t = (x - xs[lo]) / (xs[hi] - xs[lo]) if xs[hi] > xs[lo] else 0.0
    return ys[lo] + t * (ys[hi] - ys[lo])


def components(density, f_low, f_high, count, seed):
    """The components of an irregular sea: [(omega [rad/s], amplitude [m], phase [rad])].

    The band [f_low, f_high] [Hz] is cut into `count` equal bins; each bin has one component at a
    frequency drawn uniformly inside it (so the sea does not repeat itself) and carries the bin's
    energy: amplitude sqrt(2 integral_bin S df) (Simpson's rule), with a phase drawn uniformly;
    density(f) [m^2/Hz]. The same seed gives the same components (Python's Mersenne Twister,
    random.Random(seed)).
    """
    rng = random.Random(seed)
    df = (f_high - f_low) / count
    out = []
    for k in range(count):
        lo = f_low + k * df
        f = lo + rng.random() * df
        phase = 2.0 * math.pi * rng.random()
        energy = df / 6.0 * (density(lo) + 4.0 * density(lo + 0.5 * df) + density(lo + df))
        out.append((2.0 * math.pi * f, math.sqrt(2.0 * energy), phase))
    return out


def significant_height(comps):
    """Hm0 = 4 sqrt(m0) [m] of a set of components (m0 = the sum of a^2 / 2)."""
    return 4.0 * math.sqrt(sum(a * a for _, a, _ in comps) / 2.0)


def energy_period(comps):
    """Te = m_-1 / m0 [s] of a set of components."""
    m0 = sum(a * a for _, a, _ in comps) / 2.0
    m_1 = sum(a * a / (w / (2.0 * math.pi)) for w, a, _ in comps) / 2.0
    return m_1 / m0 if m0 > 0 else 0.0
