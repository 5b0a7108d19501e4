"""RM3 moored by MoorDyn in small regular waves against the frequency domain about the time domain's mean position,
with MoorDyn's linearised stiffness there (`make validate`; minutes: MoorDyn settles its lines at each offset).
Prints the validation page's table.

The time domain: systems/rm3_moordyn_regular.yaml at H = 0.25 m, a 100 s ramp, 700 s; each joint's mean and
amplitude by a least-squares fit over the last 30 periods. The lines' weight pulls the spar down (the float rides
the stroke): the chain runs about that mean, where its Jacobians, its inertia and the hydrostatic force the offset
carries (a geometric stiffness in pitch) are not those of still water. The frequency domain: Z q = J^T X of
rm3_moored's WAMIT data linearised about the mean (devices.model.linearization), the PTO's 1.2e6 N.s/m, MoorDyn's
stiffness through J_p^T K J_p: the numerical Jacobian of its static load on the spar, the lines settled 300 s at
+-0.5 m (+-0.01 rad) about the mean, the load averaged over the last 50 s, moved to the origin
(wecphys.moordyn_lines). Each amplitude within 3 % of the frequency domain's (exit code 1 otherwise); the ratios
about still water are printed too. The figures go to the validation page (tools/figures.py).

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
from orchestrator.devices.model import (  # noqa: E402
    device_data,
    frequency_response,
    linearization,
    mooring_impedance,
)
from orchestrator.devices.spec import load_device  # noqa: E402

LINES = REPO / "blocks" / "moorings" / "rm3_lines.txt"
FRAME = (0.0, 0.0, -21.29)   # m: the spar's frame below the origin
DOFS = (0, 2, 4)             # surge, heave, pitch of the six
SETTLE, H = 300.0, 0.1       # s
TOLERANCE = 0.03             # the time domain's amplitudes within 3 % of the frequency domain's
SOURCE = "tools/validate_moordyn.py"
PERIODS = (8.0, 10.0)        # s: the regular waves compared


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


def mean_and_amplitude(t, x, w):
    """(c, |X|) of x(t) = c + Re(X e^{i w t}) by least squares."""
    A = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    c0, c, s = np.linalg.lstsq(A, x, rcond=None)[0]
    return c0, abs(complex(c, -s))


def time_domain(T, joints):
    """rm3_moordyn_regular at H = 0.25 m, period T [s]: (the mean positions, the amplitudes) of the device's joints
    (names) over the last 30 periods."""
    w = 2 * math.pi / T
    result = simulate(REPO / "systems" / "rm3_moordyn_regular.yaml", start_values={
        "wave.H": 0.25, "wave.T": T, "wave.t_ramp": 100.0}, stop_time=700.0, progress=False)
    t = result.time
    last = t >= 700.0 - 30 * T
    fits = [mean_and_amplitude(t[last], result["device." + j][last], w) for j in joints]
    return np.array([f[0] for f in fits]), np.array([f[1] for f in fits])


def main():
    data = device_data(load_device(REPO / "blocks" / "devices" / "rm3_moored.yaml"), log=lambda m: None)[0]
    names = [j.name for j in data.spec.joints]
    runs = {T: time_domain(T, names) for T in PERIODS}
    mean = np.mean([m for m, _ in runs.values()], axis=0)   # linear hydrodynamics: no drift, the static offset
    rest = settled_load([0.0] * 6)
    print("static: the lines' load on the spar in still water %s N, N.m; the joints' mean positions %s m, rad"
          % (np.round(rest, 1), np.round(mean, 4)))
    figures.record("moordyn-rest-heave-load", -rest[2], "N", SOURCE, digits=3)
    figures.record("moordyn-mean-heave", mean[names.index("floating_heave")], "m", SOURCE, digits=3)
    base = [mean[0], 0.0, mean[1], 0.0, mean[2], 0.0]   # the planar joint's surge, heave, pitch at the origin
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
    about = {"still": linearization(data), "mean": linearization(data, mean)}
    geometric = about["mean"].restoring - about["still"].restoring
    figures.record("moordyn-geometric-pitch", geometric[2, 2], "N.m/rad", SOURCE, digits=3)
    print("| T [s] | about | " + " | ".join("%s TD / FD" % n for n in names) + " |")
    print("|---|---|" + "---|" * len(names))
    worst = 0.0
    for T, (_, simulated) in runs.items():
        w = 2 * math.pi / T
        impedance = mooring_impedance(data.spec, "spar", [0.0, 0.0, 0.0], K, np.zeros((6, 6)), w)
        for label, linear in about.items():
            q = np.abs(frequency_response(data, w, False, damping={"stroke": 1.2e6}, impedance=impedance,
                                          about=linear)) * 0.125
            ratios = simulated / q
            print("| %g | %s | %s |" % (T, label, " | ".join("%.4f" % r for r in ratios)))
            for n, ratio in zip(names, ratios):
                if label == "mean":
                    figures.record("moordyn-ratio-T%g-%s" % (T, n), ratio, "", SOURCE, TOLERANCE, digits=3)
                    worst = max(worst, abs(ratio - 1))
                else:
                    figures.record("moordyn-still-ratio-T%g-%s" % (T, n), ratio, "", SOURCE, digits=3)
    figures.update()
    if worst > TOLERANCE:
        sys.exit("the time domain is %.1f %% from the frequency domain about its mean: above the %g %% asked"
                 % (100 * worst, 100 * TOLERANCE))


if __name__ == "__main__":
    main()
