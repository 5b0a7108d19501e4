"""A measured (or imported) surface-elevation time series as wave components (WEC-Sim's elevationImport): the
record's Fourier series, kept over the band where the body's excitation is known, so that the excitation is
Re sum a_k X(w_k) e^{i (w_k t + p_k)}, the same as the convolution of the record with the excitation's impulse
response over that band (exact for the record's periodic extension, without the impulse response's truncation).

Standard library only: the record is averaged over blocks of M samples down to a step that still resolves the band
(DECIMATED_NYQUIST times its top; M a divisor of the record's length where one is near, so that the blocks cover
it), the average's response sin(M w dt / 2) / (M sin(w dt / 2)) divided out of each
component, and its discrete Fourier transform taken at the bins inside the band (k / (N M dt) Hz, the record's
own length: no padding)."""

import cmath
import csv
import math

#: the averaged record's Nyquist frequency is at least this many times the band's top
DECIMATED_NYQUIST = 4.0
#: components below this fraction of the largest amplitude are left out (they carry < 1e-8 of its energy)
SMALLEST = 1e-4
#: a record's sampling step may vary by this fraction (rounding of the time column)
STEP_TOLERANCE = 1e-6
MAX_SAMPLES = 50_000_000


def read_elevation(path):
    """(times [s], eta [m]) of a CSV of two columns `time [s], eta [m]` (a header row allowed) or of WEC-Sim's MATLAB
    file (an N x 2 array, `etaData`; needs scipy); ValueError naming the row and the fix for a gap, a NaN, times
    that do not increase, or fewer than 16 samples."""
    if str(path).lower().endswith(".mat"):
        try:
            from scipy.io import loadmat
        except ImportError:
            raise ValueError("%s: a .mat file needs scipy in the Python that runs the FMU: give a CSV "
                             "(time [s], eta [m]) instead" % path) from None
        arrays = {k: v for k, v in loadmat(path).items() if not k.startswith("__")}
        data = arrays.get("etaData", next(iter(arrays.values()), None)) if arrays else None
        if data is None or len(getattr(data, "shape", ())) != 2 or data.shape[1] != 2:
            raise ValueError("%s: expected an N x 2 array etaData (time [s], eta [m]), found %s"
                             % (path, ", ".join(arrays) or "none"))
        rows = [(float(a), float(b)) for a, b in data]
        first = 1
    else:
        rows, first = [], 0   # first: the line of the first sample
        with open(path, newline="") as f:
            for number, row in enumerate(csv.reader(f), 1):
                if not row or not "".join(row).strip():
                    continue
                try:
                    values = (float(row[0]), float(row[1]))
                except (ValueError, IndexError):
                    if rows or number > 1:
                        raise ValueError("%s: row %d: expected two numbers (time [s], eta [m]), got %r"
                                         % (path, number, row)) from None
                    continue   # the header
                first = first or number
                rows.append(values)
                if len(rows) > MAX_SAMPLES:
                    raise ValueError("%s: more than %d samples" % (path, MAX_SAMPLES))
    if len(rows) < 16:
        raise ValueError("%s: %d samples: an elevation record needs at least 16" % (path, len(rows)))
    for k, (t, eta) in enumerate(rows):
        if not (math.isfinite(t) and math.isfinite(eta)):
            raise ValueError("%s: row %d: %r is not a finite number: fill or cut the record"
                             % (path, k + first, (t, eta)))
    step = rows[1][0] - rows[0][0]
    if not step > 0:
        raise ValueError("%s: row %d: the times do not increase" % (path, first + 1))
    for k in range(1, len(rows)):
        dt = rows[k][0] - rows[k - 1][0]
        if abs(dt - step) > max(STEP_TOLERANCE * step, 1e-9):
            raise ValueError("%s: row %d: the time steps from %.6g s to %.6g s (%.6g s, the record's step is "
                             "%.6g s, its first): a gap or an uneven step; resample the record evenly"
                             % (path, k + first, rows[k - 1][0], rows[k][0], dt, step))
    return [t for t, _ in rows], [eta for _, eta in rows]


def dft_bin(values, k):
    """sum_n x_n e^{-2 pi i k n / N} of the list (N its length): one bin of its discrete Fourier transform."""
    turn = cmath.exp(-2j * math.pi * k / len(values))
    z, total = 1.0 + 0.0j, 0.0j
    for x in values:
        total += x * z
        z *= turn
    return total


def elevation_components(times, eta, w_lo, w_hi):
    """[(omega [rad/s], amplitude [m], phase [rad])] of the record inside [w_lo, w_hi], eta(t) = sum a cos(w t + p)
    over the record (t the record's own time), and the fraction of the record's variance they carry."""
    dt = (times[-1] - times[0]) / (len(times) - 1)
    most = max(1, int(math.pi / (DECIMATED_NYQUIST * w_hi * dt)))
    m = max(d for d in range(1, most + 1) if len(eta) % d == 0)   # blocks that cover the record, if they can
    m = m if 4 * m >= most else most
    blocks = len(eta) // m
    mean = sum(eta[:blocks * m]) / (blocks * m)
    averaged = [sum(eta[k * m:(k + 1) * m]) / m - mean for k in range(blocks)]
    t0 = times[0] + 0.5 * (m - 1) * dt   # the first block's centre
    size, step = blocks, m * dt
    comps = []
    for k in range(max(1, math.ceil(w_lo * size * step / (2 * math.pi))), (size + 1) // 2):
        w = 2 * math.pi * k / (size * step)
        if w > w_hi:
            break
        gain = 1.0 if m == 1 else math.sin(m * w * dt / 2) / (m * math.sin(w * dt / 2))
        c = dft_bin(averaged, k) * 2.0 / size
        comps.append((w, abs(c) / gain, cmath.phase(c) - w * t0, abs(c)))
    largest = max((c[1] for c in comps), default=0.0)
    comps = [c for c in comps if c[1] >= SMALLEST * largest]
    variance = sum(x * x for x in averaged) / blocks
    kept = sum(c[3] ** 2 / 2 for c in comps)   # of the averaged record, as its variance
    return [c[:3] for c in comps], (kept / variance if variance > 0 else 1.0)
