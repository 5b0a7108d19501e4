"""RM3 moored by MoorDyn in small regular waves against the frequency domain with MoorDyn's linearised stiffness
(`make validate`; minutes: MoorDyn settles its lines at each offset). Prints the README's table.

MoorDyn's stiffness at the planar joint's origin (surge, heave, pitch) is the numerical Jacobian of its static load
on the spar: the lines settled 300 s at +-0.5 m (+-0.01 rad) about the spar's static equilibrium with the lines
(found first), the load averaged over the last 50 s, moved to the origin (wecphys.moordyn_lines). The frequency
domain: Z q = J^T X of rm3_moored's WAMIT data with that stiffness through J_p^T K J_p (devices.model), the PTO's
1.2e6 N.s/m; the time domain: systems/rm3_moordyn_regular.yaml at H = 0.25 m, a 100 s ramp, 700 s, amplitudes by a
least-squares fit (with a constant: the mean offset) over the last 30 periods, each within 3 % of the frequency
domain's (exit code 1 otherwise). The figures go to the validation page (tools/figures.py).

    .venv/bin/python tools/validate_moordyn.py
"""
import math
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "blocks"))
sys.path.insert(0, str(REPO / "tools"))

import figures  # noqa: E402  (tools/figures.py, beside this script)
from orchestrator.blocks.wecphys.moordyn_lines import MooringLines, frame_motion, load_at_point  # noqa: E402

from orchestrator import simulate  # noqa: E402
from orchestrator.devices.model import device_data, frequency_response, mooring_impedance  # noqa: E402
from orchestrator.devices.spec import load_device  # noqa: E402

LINES = REPO / "blocks" / "moorings" / "rm3_lines.txt"
FRAME = (0.0, 0.0, -21.29)   # m: the spar's frame below the origin
DOFS = (0, 2, 4)             # surge, heave, pitch of the six
SETTLE, H = 300.0, 0.1       # s
TOLERANCE = 0.03             # the time domain's amplitudes within 3 % of the frequency domain's
SOURCE = "tools/validate_moordyn.py"


def settled_load(x):
    """MoorDyn's load at the origin [N, N.m] with the origin displaced by x (six) and held, after SETTLE s."""
    lines = MooringLines(str(LINES))
    pose, rate, r = frame_motion((0.0, 0.0, 0.0), FRAME, x, [0.0] * 6)
    lines.initialize(pose, rate)
    loads = []
    for n in range(int(SETTLE / H)):
        load = lines.step(pose, rate, n * H, H)
        if n * H >= SETTLE - 50.0:
            loads.append(load_at_point(load, r))
    lines.close()
    return np.mean(loads, axis=0)


def phasor(t, x, w):
    """|X| of x(t) = c + Re(X e^{i w t}) by least squares."""
    A = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    _, c, s = np.linalg.lstsq(A, x, rcond=None)[0]
    return abs(complex(c, -s))


def main():
    data = device_data(load_device(REPO / "blocks" / "devices" / "rm3_moored.yaml"), log=lambda m: None)[0]
    heave_stiffness = (data.J.T @ data.stiffness @ data.J)[1, 1]
    rest = settled_load([0.0] * 6)
    z_eq = rest[2] / heave_stiffness   # the lines' weight on the spar, against the hydrostatics of both bodies
    base = [0.0, 0.0, z_eq, 0.0, 0.0, 0.0]
    print("static: the lines' load at rest %s N, N.m; the spar's equilibrium %.3f m" % (np.round(rest, 1), z_eq))
    K = np.zeros((6, 6))
    for j, step in zip(DOFS, (0.5, 0.5, 0.01)):
        plus, minus = list(base), list(base)
        plus[j] += step
        minus[j] -= step
        K[:, j] = -(settled_load(plus) - settled_load(minus)) / (2 * step)
    print("MoorDyn's linearised stiffness at the origin (surge, heave, pitch):")
    print(np.array2string(K[np.ix_(DOFS, DOFS)], precision=4))
    for name, (i, j), unit in [("surge", (0, 0), "N/m"), ("heave", (2, 2), "N/m"), ("pitch", (4, 4), "N.m/rad"),
                               ("surge-pitch", (0, 4), "N")]:
        figures.record("moordyn-stiffness-" + name, K[i, j], unit, SOURCE, digits=3)
    names = [j.name for j in data.spec.joints]
    print("| T [s] | " + " | ".join("%s TD / FD" % n for n in names) + " |")
    print("|---|" + "---|" * len(names))
    worst = 0.0
    for T in (8.0, 10.0):
        w = 2 * math.pi / T
        impedance = mooring_impedance(data.spec, "spar", [0.0, 0.0, 0.0], K, np.zeros((6, 6)), w)
        q = np.abs(frequency_response(data, w, False, damping={"stroke": 1.2e6}, impedance=impedance)) * 0.125
        result = simulate(REPO / "systems" / "rm3_moordyn_regular.yaml", start_values={
            "wave.H": 0.25, "wave.T": T, "wave.t_ramp": 100.0}, stop_time=700.0, progress=False)
        t = result.time
        last = t >= 700.0 - 30 * T
        ratios = [phasor(t[last], result["device." + n][last], w) / q[k] for k, n in enumerate(names)]
        print("| %g | %s |" % (T, " | ".join("%.4f" % r for r in ratios)))
        for n, ratio in zip(names, ratios):
            figures.record("moordyn-ratio-T%g-%s" % (T, n), ratio, "", SOURCE, TOLERANCE, digits=3)
            worst = max(worst, abs(ratio - 1))
    figures.update()
    if worst > TOLERANCE:
        sys.exit("the time domain is %.1f %% from the frequency domain: above the %g %% asked"
                 % (100 * worst, 100 * TOLERANCE))


if __name__ == "__main__":
    main()
