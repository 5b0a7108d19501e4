"""The step guard: before a run, each PTO coupled explicitly to a joint is checked for the divergence a stiff coupling
gives at the chosen step, and a warning gives the largest step that does not diverge.

An explicit coupling hands the device the PTO's force as one value per step, made of its values at the step's start
and one step before (kernel.input_weights); with a damping c on a joint of inertia m the force lags the motion, and
the loop diverges once c dt is of the order of m (held force: c dt > 2 m; the midpoint's extrapolation: c dt > m).
The guard takes the device's linearization that our FMUs declare (org.wec-fmu Joints: inertia D, stiffness K and the
joints' damping at the start state; Force: the joints each input acts on) and the PTO's (Impedance: F = k x + c v,
its c and k as the system sets them) and finds the spectral radius of one step of the coupled linear loop: the
device's step exact for its linear part (as its FMU takes it), the force combined as the kernel combines it. It
leaves out the radiation memory and the generator's own dynamics (both only damp), iterative coupling (implicit)
and `feedthrough: none` (its extra lag; the guard says so).
"""

from __future__ import annotations

import math

import numpy as np

from .introspect import fmu_annotation, fmu_annotations
from .kernel import execution_order, input_weights
from .system import System

#: a step diverges when one step of the coupled loop grows a disturbance by more than this fraction (an explicitly
#: coupled spring alone grows by (omega dt)^2 / 4 a step, which the radiation the guard leaves out damps): then it grows
#: e-fold within a thousand steps
GROWTH = 1e-3


def loop_matrix(mass, stiffness, damping, gains, position, rate, c, k, dt, lags):
    """One step of the linear loop, z_{n+1} = T z_n with z_n = (s_n, s_{n-1}, ...), s = (q, q') of the joints:
    D q'' + C q' + K q = g F over the step, F = sum_j lags[j] (k q_x + c q'_v)(s_{n-j}) (q_x, q'_v: the joint position
    and rate the PTO reads). Returns T."""
    from scipy.linalg import expm

    D, K, C = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (mass, stiffness, damping))
    n = len(D)
    Dinv = np.linalg.inv(D)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Dinv @ K, -Dinv @ C]])
    B = np.concatenate([np.zeros(n), Dinv @ np.asarray(gains, dtype=float)])[:, None]
    big = np.zeros((2 * n + 1, 2 * n + 1))
    big[: 2 * n, : 2 * n], big[: 2 * n, 2 * n :] = A * dt, B * dt
    E = expm(big)  # Van Loan: [[Phi, Gamma], [0, 1]], Gamma the response to a force held over the step
    Phi, Gamma = E[: 2 * n, : 2 * n], E[: 2 * n, 2 * n :]
    G = np.zeros((1, 2 * n))
    G[0, position] += k
    G[0, n + rate] += c
    depth = len(lags)
    T = np.zeros((2 * n * depth, 2 * n * depth))
    T[: 2 * n, : 2 * n] = Phi
    for j, a in enumerate(lags):
        T[: 2 * n, 2 * n * j : 2 * n * (j + 1)] += a * (Gamma @ G)
    for j in range(1, depth):  # the history shifts by one step
        T[2 * n * j : 2 * n * (j + 1), 2 * n * (j - 1) : 2 * n * j] = np.eye(2 * n)
    return T


def continuous_growth(model: dict, c: float, k: float) -> float:
    """The largest real part [1/s] of the eigenvalues of the coupled joints with the PTO's force applied at once (no
    step): positive when the system itself is unstable (a negative stiffness k beyond the joint's own)."""
    D, K, C = (np.atleast_2d(np.asarray(model[key], dtype=float)) for key in ("mass", "stiffness", "damping"))
    n = len(D)
    g = np.asarray(model["gains"], dtype=float)[:, None]
    Kc, Cc = K.copy(), C.copy()
    Kc[:, model["position"]] -= (g * k)[:, 0]
    Cc[:, model["rate"]] -= (g * c)[:, 0]
    Dinv = np.linalg.inv(D)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Dinv @ Kc, -Dinv @ Cc]])
    return float(np.max(np.linalg.eigvals(A).real))


def spectral_radius(T) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(T))))


def largest_stable_step(model: dict, c: float, k: float, dt: float, lags) -> float:
    """The largest step <= dt at which the loop (model: loop_matrix's mass ... rate) does not diverge (GROWTH): dt
    itself when it does not, 0.0 when the coupled system itself is unstable (continuous_growth), else found by
    halving then bisection (to 1 %)."""
    if continuous_growth(model, c, k) > 0:
        return 0.0

    def stable(h):
        return spectral_radius(loop_matrix(**model, c=c, k=k, dt=h, lags=lags)) <= 1.0 + GROWTH

    if stable(dt):
        return dt
    low = dt
    for _ in range(40):
        low /= 2
        if stable(low):
            break
    else:
        return 0.0
    high = 2 * low
    while high - low > 0.01 * low:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if stable(mid) else (low, mid)
    return low


def force_lags(system: System, pto: str, device: str) -> list[float]:
    """The weights of F(s_n), F(s_{n-1}) in the force the device gets over step n (explicit coupling, the
    feedthrough correction on): the device's input weights, and where the PTO steps first (Gauss-Seidel) the PTO's
    own input weights inside its end-of-step value."""
    gauss_seidel = system.algorithm == "gauss-seidel"
    order = execution_order(system)
    pto_first = gauss_seidel and order.index(pto) < order.index(device)
    cur, prev = input_weights(system.input_approximation, pto_first)
    if not pto_first:
        return [cur, prev]
    own_cur, own_prev = input_weights(system.input_approximation, False)  # the PTO's input: the device not stepped
    return [cur * own_cur + prev, cur * own_prev]


def _value(system: System, component: str, name: str) -> float:
    comp = system.components[component]
    value = comp.start.get(name, comp.variables[name].start)
    return float(value) if value is not None else 0.0


#: an explicit coupling stays accurate (its books within about 1 %) while c dt is below this fraction of the joint's
#: inertia (RM3: 5e6 N.s/m at 0.1 s against 1.67e6 kg; it diverges near c dt = m)
ACCURATE_FRACTION = 1.0 / 3.0


def _couplings(system: System):
    """(pto, device, force input, the joint's loop model, c, k) of each PTO (an FMU declaring its Impedance) whose
    force drives a device's joint that declares its linearization."""
    feeds = {c.target: c for c in system.connections}  # an input's connection
    for pto, comp in system.components.items():
        impedance = fmu_annotation(comp.fmu, "Impedance")
        if not impedance:
            continue
        for connection in system.connections:
            if connection.source != (pto, impedance.get("force")):
                continue
            device, force_input = connection.target
            model = _joint_model(system, device, force_input, feeds, pto, impedance, connection.factor)
            if model is None:
                continue
            c = max(_value(system, pto, name) for name in impedance.get("damping", "c").split())
            k = _value(system, pto, impedance.get("stiffness", "k"))
            yield pto, device, force_input, model, c, k


def accurate_steps(system: System) -> dict[str, float]:
    """{pto: the longest step [s] at which its explicit coupling stays accurate, ACCURATE_FRACTION m / c} of the
    PTOs the guard models (with damping)."""
    return {
        pto: ACCURATE_FRACTION * model["m"] / (c * abs(model["rate_factor"]))
        for pto, _, _, model, c, _ in _couplings(system)
        if c > 0 and model["rate_factor"]
    }


def step_warnings(system: System) -> list[str]:
    """A warning per PTO whose explicit coupling with a joint diverges at the system's step, with the largest step
    that does not (see the module's docstring); [] for iterative coupling."""
    if system.coupling != "explicit":
        return []
    warnings = []
    for pto, device, force_input, model, c, k in _couplings(system):
        lags = force_lags(system, pto, device)
        c_read, k_read = c * model["rate_factor"], k * model["position_factor"]  # as the PTO reads the joint
        safe = largest_stable_step(model["model"], c_read, k_read, system.step_size, lags)
        if safe >= system.step_size:
            continue
        joint = model["label"]
        if safe == 0.0:
            warnings.append(
                "%s on %s.%s: the coupled joint is unstable at any step (c = %.4g, k = %.4g on joint %s, of "
                "stiffness %.4g): check the PTO's c and k" % (pto, device, force_input, c, k, joint, model["K"])
            )
            continue
        warnings.append(
            "%s on %s.%s: c = %.4g and k = %.4g against joint %s (inertia %.4g) diverge with the explicit "
            "coupling at the step %.4g s: the largest step that does not is about %.3g s (or lower c, or use "
            "coupling: iterative)%s"
            % (
                pto,
                device,
                force_input,
                c,
                k,
                joint,
                model["m"],
                system.step_size,
                safe,
                "; with feedthrough: none, smaller still" if system.feedthrough == "none" else "",
            )
        )
    return warnings


def _joint_model(system, device, force_input, feeds, pto, impedance, factor):
    """loop_matrix's model of the device's joints as its FMU declares them, the PTO reading the joint outputs it is
    connected to, or None (the device declares no linearization, or the PTO does not read its joints)."""
    comp = system.components[device]
    joints = fmu_annotation(comp.fmu, "Joints")
    force = next((f for f in fmu_annotations(comp.fmu, "Force") if f.get("input") == force_input), None)
    if not joints or not force:
        return None
    positions, rates = joints["positions"].split(), joints["rates"].split()
    n = len(positions)
    numbers = {
        key: np.array([float(x) for x in joints[key].split()]).reshape(n, n) for key in ("mass", "stiffness", "damping")
    }
    gains = np.zeros(n)
    words = force["gains"].split()
    for j, g in zip(words[::2], words[1::2]):
        gains[int(j)] += float(g) * factor
    source_v = feeds.get((pto, impedance.get("velocity")))
    source_x = feeds.get((pto, impedance.get("position")))
    if source_v is None or source_v.source[0] != device or source_v.source[1] not in rates:
        return None
    rate = rates.index(source_v.source[1])
    position, position_factor = rate, 0.0  # a PTO that reads no position of the joint: its k acts on nothing here
    if source_x is not None and source_x.source[0] == device and source_x.source[1] in positions:
        position, position_factor = positions.index(source_x.source[1]), source_x.factor
    effective = 1.0 / float(np.linalg.inv(numbers["mass"])[rate, rate])  # the joint's inertia, the others free
    stiffness = numbers["stiffness"]
    free = [i for i in range(n) if i != rate]
    K = float(stiffness[rate, rate])
    if free:
        K -= float(stiffness[rate, free] @ np.linalg.pinv(stiffness[np.ix_(free, free)]) @ stiffness[free, rate])
    return {
        "model": {
            "mass": numbers["mass"],
            "stiffness": numbers["stiffness"],
            "damping": numbers["damping"],
            "gains": gains,
            "position": position,
            "rate": rate,
        },
        "rate_factor": source_v.factor,
        "position_factor": position_factor,
        "label": positions[rate],
        "m": effective,
        "K": K if math.isfinite(K) else float("nan"),
    }
