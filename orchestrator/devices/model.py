"""A device's equations from its chain and its BEM data, and the data modules its FMUs carry.

Generalized coordinates q are the joint variables. The moved body DOFs (the rows of the bodies' stacked
Jacobians that are not zero: RM3's float and spar heave, OSWEC's flap pitch) carry the hydrodynamics:

    (D + J^T A_inf J) q'' + J^T F_rad + (J^T C_hs J + K) q = J^T F_exc - F_pto - c q',
    x' = A_r x + B_r J q',   F_rad = C_r x,

D = sum_b J_b^T M_b J_b the chain's rigid-body mass matrix, the radiation memory of the moved DOFs one
multi-input multi-output state space (each significant entry of K(i omega) fitted, hydro.radiation). With
`b2b` off the bodies' hydrodynamic interaction (the off-body blocks of A_inf, A, B) is left out, as WEC-Sim
does by default. `frequency_response` is the same model in the frequency domain, straight from the BEM data
(no fit): the reference the time domain is checked against.
"""

from __future__ import annotations

import logging
import math
import pprint
from dataclasses import dataclass, field

import numpy as np

from ..errors import UserError
from ..hydro.model import spring_functions
from ..hydro.radiation import TOLERANCE, data_warnings, fit_radiation, tolerance_notes
from .bem import axisymmetric, check_dataset, device_dataset, displaced_volumes, haskind_ratio, panel_sizes
from .configuration import Configuration, configuration
from .kinematics import check_hydrostatics, jacobian, moved_dofs, rigid_inertia
from .spec import DeviceSpec

LOG = logging.getLogger(__name__)

#: a radiation entry whose damping stays below this fraction of the largest is left out of the state space
NEGLIGIBLE = 1e-3
#: a fit worse than this many times its tolerance, or a passivity lift above MAX_LIFT of the largest damping, fails
#: the build unless the device file says accept_fit: true
REFUSE_FACTOR = 5.0
MAX_LIFT = 0.05
#: an entry is fitted up to the highest frequency where |B| is at least FIT_FLOOR of its peak
FIT_FLOOR = 0.05
#: a wave band or a fit band holds at least this many of the data's frequencies
MIN_BAND = 3
#: the fit sees each entry at this many frequencies at least, interpolated linearly between the BEM's: a fit of
#: high order to a coarse grid (RM3's 16 frequencies) otherwise puts sharp resonances between them that no error
#: at the grid sees, and the state space stops being passive
DENSE_FIT = 200


def output_name(dof: str) -> str:
    """'float__Heave' -> 'float_heave': the device FMU's output of that body DOF."""
    body, _, name = dof.partition("__")
    return "%s_%s" % (body, name.lower())


def dof_unit(dof: str) -> tuple[str, str]:
    """(motion unit, force unit) of a body DOF."""
    return ("m", "N") if dof.split("__")[1] in ("Surge", "Sway", "Heave") else ("rad", "N.m")


@dataclass
class DeviceData:
    """What a device's FMUs carry, in SI units; matrices as numpy arrays."""

    spec: DeviceSpec
    dofs: list  # the moved body DOFs, '<body>__<Dof>'
    J: np.ndarray  # moved DOFs x joints
    rigid_mass: np.ndarray  # D, joints x joints
    omegas: np.ndarray  # rad/s, the frequencies kept
    added_mass: np.ndarray  # omega x dofs x dofs (radiating, influenced as Capytaine: [w, j, i])
    damping: np.ndarray  # same shape
    added_mass_inf: np.ndarray  # dofs x dofs
    stiffness: np.ndarray  # hydrostatic (gravity included), dofs x dofs
    excitation: np.ndarray  # omega x dofs, e^{+i omega t}, per metre of wave amplitude
    wave_omegas: np.ndarray  # the waves' band (a part of omegas)
    radiation: dict  # b2b (True/False) -> {"A", "B", "C", "fits"} in the moved DOFs
    notes: list = field(default_factory=list)  # what the checks and the fits said
    source: str = ""
    warnings: list = field(default_factory=list)  # of the notes, what every run of its FMUs repeats (data_warnings)

    def interaction(self, b2b: bool) -> np.ndarray:
        """dofs x dofs: 1 where an entry is kept (all with b2b, the same body's only without)."""
        bodies = [d.split("__")[0] for d in self.dofs]
        return np.array([[1.0 if b2b or a == b else 0.0 for b in bodies] for a in bodies])


def device_data(spec: DeviceSpec, cache_dir=None, log=LOG.info) -> tuple[DeviceData, bool]:
    """A device's hydrodynamics on its chain: the BEM dataset (solved, cached or imported), checked, the chain's
    Jacobians at q = 0, the radiation fitted with and without body-to-body interaction.

    Parameters
    ----------
    spec
        The device file, read (`orchestrator.devices.spec.load_device`).
    cache_dir
        Where solved BEM data are kept (None: the project's cache).
    log
        Called with each line of progress and each check's note.

    Returns
    -------
    tuple
        (the DeviceData, whether the BEM data were solved now).
    """
    ds, solved = device_dataset(spec, cache_dir=cache_dir, log=log)
    volumes = displaced_volumes(spec)
    for b in spec.moving:  # the data's own displaced volume, where it gives one, is what floats the body
        volume = ds.attrs.get("displaced_volume_m3 %s" % b.name)
        if volume is not None:
            volumes[b.name] = float(volume)
            if b.equilibrium:
                b.mass = spec.rho * volumes[b.name]
    dofs, J, blocks = moved_dofs(spec)
    D = sum(
        (
            Jb.T @ rigid_inertia(b.mass, b.center_of_mass, b.inertia, b.reference_point) @ Jb
            for b, Jb in zip(spec.moving, blocks)
        ),
        np.zeros((len(spec.joints),) * 2),
    )
    check_hydrostatics(spec, {name: spec.rho * v for name, v in volumes.items()})
    heave = [d for d in dofs if d.endswith("__Heave")]
    haskind = (
        {d: haskind_ratio(ds, d, spec.rho, spec.g, spec.water_depth) for d in heave}
        if heave and axisymmetric(spec)
        else {}
    )
    try:
        check = check_dataset(ds, dofs, panel_sizes(spec) if spec.bem_file is None else None, spec.wave_max, haskind)
    except ValueError as exc:
        raise UserError(spec.path, spec.lines.get("bem", 0), "bem", str(exc)) from None
    for note in check.notes:
        log("  %s: %s" % (spec.name, note))
    kept = check.kept
    sub = ds.isel(omega=kept)
    omegas = sub.omega.values
    for key, top in (("waves.max", spec.wave_max), ("fit.max", spec.fit_max)):
        if top is not None and np.count_nonzero(omegas <= top * (1 + 1e-12)) < MIN_BAND:
            raise UserError(
                spec.path,
                spec.lines.get(key.split(".")[0], 0),
                key,
                "%g rad/s leaves fewer than %d of the BEM data's frequencies (%.4g to %.4g rad/s) below it: give a "
                "max inside the data" % (top, MIN_BAND, omegas[0], omegas[-1]),
            )
    order = ("omega", "radiating_dof", "influenced_dof")
    A = sub.added_mass.sel(radiating_dof=dofs, influenced_dof=dofs).transpose(*order).values
    B = sub.radiation_damping.sel(radiating_dof=dofs, influenced_dof=dofs).transpose(*order).values
    A_inf = ds.added_mass_inf.sel(radiating_dof=dofs, influenced_dof=dofs).transpose("radiating_dof", "influenced_dof")
    C = ds.hydrostatic_stiffness.sel(influenced_dof=dofs, radiating_dof=dofs).transpose(
        "influenced_dof", "radiating_dof"
    )
    X = np.conj(sub.excitation_force.sel(influenced_dof=dofs).values)  # Capytaine's e^{-i omega t} to e^{+i omega t}
    top = spec.wave_max if spec.wave_max is not None else omegas[-1]
    data = DeviceData(
        spec,
        dofs,
        J,
        D,
        omegas,
        A,
        B,
        A_inf.values,
        C.values,
        X,
        omegas[omegas <= top * (1 + 1e-12)],
        {},
        list(check.notes),
        str(ds.attrs.get("source", "")),
    )
    data.warnings.extend(check.notes)
    for b in spec.moving:
        if not b.inertia_given:
            data.notes.append(
                "body %s has no inertia in its file: none is needed, no joint turns it (its rotations are not modelled)"
                % b.name
            )
            data.warnings.append(data.notes[-1])
    for b2b in (True, False) if spec.b2b else (False,):
        data.radiation[b2b] = _fit(data, b2b, log)
    return data, solved


def _fit(data: DeviceData, b2b: bool, log) -> dict:
    """The moved DOFs' radiation memory as one state space (block diagonal: one fit per significant entry)."""
    m = len(data.dofs)
    mask = data.interaction(b2b)
    largest = np.max(np.abs(data.damping))
    entries, tops = [], []
    for j in range(m):  # radiating (the velocity in)
        for i in range(m):  # influenced (the force out)
            Bij = data.damping[:, j, i]
            if not mask[i, j] or np.max(np.abs(Bij)) < NEGLIGIBLE * largest:
                continue
            band = _fit_band(data.omegas, Bij, data.spec.fit_max)
            w = data.omegas[band]
            dense = np.linspace(w[0], w[-1], max(DENSE_FIT, len(w)))  # between coarse BEM frequencies too
            a, b = np.interp(dense, w, data.added_mass[band, j, i]), np.interp(dense, w, Bij[band])
            entries.append((j, i, dense, a, b, data.added_mass_inf[j, i]))
            tops.append(float(w[-1]))
    radiation = fit_radiation(entries, m, max(tops))  # passive over the band the fits cover
    notes = [note if b2b else "b2b off: " + note for note in radiation.pop("notes")]
    fits = {}
    for (j, i, ss), top in zip(radiation.pop("blocks"), tops):
        fits["%s <- %s" % (data.dofs[i], data.dofs[j])] = (ss.order, ss.error_damping, ss.error_added_mass, top)
    missed = tolerance_notes(fits, "" if b2b else " (b2b off)")
    notes += missed
    for note in notes:
        LOG.warning("%s: %s", data.spec.name, note)
        log("  %s: %s" % (data.spec.name, note))
    data.notes.extend(notes)
    lift = radiation.get("lift") or 0.0
    data.warnings.extend(data_warnings(missed, lift, "" if b2b else "b2b off: "))
    if not data.spec.accept_fit:
        _refuse_bad_fit(data, fits, lift, b2b)
    return {**radiation, "fits": fits}


def _refuse_bad_fit(data: DeviceData, fits: dict, lift: float, b2b: bool) -> None:
    """One line naming the device file, the entry, its errors and the fix, when a fit misses its tolerance by more
    than REFUSE_FACTOR or the passivity lift exceeds MAX_LIFT: such FMUs would be wrong by several percent."""
    where = "" if b2b else " (b2b off)"
    bad = [(key, fit) for key, fit in fits.items() if max(fit[1], fit[2]) > REFUSE_FACTOR * TOLERANCE]
    if bad:
        key, (order, err_b, err_a, top) = bad[0]
        problem = (
            "the radiation fit of %s%s misses the %g %% tolerance by more than %g times: order %d, errors %.3g %% "
            "(damping) and %.3g %% (added mass)"
            % (key, where, 100 * TOLERANCE, REFUSE_FACTOR, order, 100 * err_b, 100 * err_a)
        )
    elif lift > MAX_LIFT:
        top = max(fit[3] for fit in fits.values())
        problem = (
            "the radiation state space%s needs a passivity lift of %.3g of the largest damping (more than %g %%) "
            "to take no energy from the waves: the fit is far off its data" % (where, lift, 100 * MAX_LIFT)
        )
    else:
        return
    raise UserError(
        data.spec.path,
        data.spec.lines.get("fit", data.spec.lines.get("bem", 0)),
        "fit",
        "%s; fit it over a narrower band (fit: {max: ...} in rad/s; it now reaches %.3g rad/s) or take fewer waves "
        "(waves: {max: ...}), or build it anyway with accept_fit: true (its runs then say so in their warnings)"
        % (problem, top),
    )


def _fit_band(omegas, damping, top=None):
    """The frequencies an entry is fitted over: up to the highest at which |B| is still FIT_FLOOR of its peak, and
    at most `top` (the device's `fit.max`). Beyond, the entry radiates next to nothing, and the noise of
    A(omega) - A_inf (times omega in K(i omega)) would drive the fit (WEC-Sim's RM3 spar: 6 % errors over the
    whole band, 1 % over this one)."""
    strong = np.nonzero(np.abs(damping) >= FIT_FLOOR * np.max(np.abs(damping)))[0]
    end = omegas[strong[-1]] if top is None else min(omegas[strong[-1]], top)
    return omegas <= end * (1 + 1e-12)


def interpolated(data: DeviceData, omega: float):
    """(A(omega), B(omega), X(omega)) in the moved DOFs, linear in omega between the BEM frequencies."""
    w = data.omegas
    if not w[0] <= omega <= w[-1]:
        raise ValueError("omega = %g rad/s is outside the BEM band [%g, %g] rad/s" % (omega, w[0], w[-1]))
    k = min(int(np.searchsorted(w, omega, side="right")) - 1, len(w) - 2)
    t = (omega - w[k]) / (w[k + 1] - w[k])

    def lerp(a):
        return a[k] + t * (a[k + 1] - a[k])

    return lerp(data.added_mass), lerp(data.damping), lerp(data.excitation)


@dataclass
class Linearization:
    """A device's chain linearised about joint positions q [m, rad]: what its frequency domain takes."""

    q: np.ndarray  # the joints' positions [m, rad]
    J: np.ndarray  # J_h(q): the body DOFs' velocities per joint rate, dofs x joints
    rigid_mass: np.ndarray  # D(q), joints x joints [kg, kg.m, kg.m2]
    restoring: np.ndarray  # the hydrostatics' stiffness about q, joints x joints [N/m, N, N.m/rad]


def linearization(data: DeviceData, q=None) -> Linearization:
    """The device's chain linearised about joint positions q.

    About an offset (a spar pulled down by its mooring lines' weight) J_h(q) and D(q) move with the chain, and the
    hydrostatic force the offset carries turns with it: a stiffness the still-water pose does not have and the
    time domain, whose chain is evaluated at q, has (`orchestrator.devices.configuration`).

    Parameters
    ----------
    data
        The device's data (`device_data`).
    q
        The joints' positions [m, rad], in the device file's order; None: the still-water pose (the data's own J
        and D, no sympy).

    Returns
    -------
    Linearization
        J_h(q), D(q) and the hydrostatics' stiffness d/dq [(dX/dq)^T C_hs X] at q.
    """
    n = len(data.spec.joints)
    if q is None or not np.any(q):
        return Linearization(np.zeros(n), data.J, data.rigid_mass, data.J.T @ data.stiffness @ data.J)
    q = np.asarray(q, dtype=float)
    if q.shape != (n,):
        raise ValueError("q has %d values, device %s has %d joints" % (q.size, data.spec.name, n))
    conf = configuration(data.spec, data.dofs)
    at = conf.values(q)
    return Linearization(q, at["jacobian"], at["rigid_mass"], conf.restoring_stiffness(data.stiffness, q))


def frequency_response(
    data: DeviceData,
    omega: float,
    b2b: bool = True,
    damping=None,
    stiffness=None,
    impedance=None,
    about: Linearization | None = None,
) -> np.ndarray:
    """The joints' complex amplitudes in a regular wave: Z q = J^T X with linear PTOs.

    Parameters
    ----------
    data
        The device's data (`device_data`).
    omega
        The wave's frequency [rad/s], inside the BEM data's band (coefficients interpolated linearly).
    b2b
        With body-to-body interaction (the device file must model it).
    damping, stiffness
        {joint: N.s/m or N.m.s/rad}, {joint: N/m or N.m/rad}: PTOs on the joints, added to the joints' own.
    impedance
        A joints x joints matrix added to Z (a mooring's: `mooring_impedance`).
    about
        The chain linearised about a mean position (`linearization`); None: about the still-water pose.

    Returns
    -------
    numpy.ndarray
        The joints' complex amplitudes per metre of wave amplitude [m/m, rad/m], e^{+i omega t}.
    """
    if b2b and not data.spec.b2b:
        raise ValueError("device %s models no body-to-body interaction (b2b: false in its file)" % data.spec.name)
    A, B, X = interpolated(data, omega)
    mask = data.interaction(b2b)
    about = about or linearization(data)
    J = about.J
    joints = data.spec.joints
    c = np.diag([j.damping + (damping or {}).get(j.name, 0.0) for j in joints])
    k = np.diag([j.stiffness + (stiffness or {}).get(j.name, 0.0) for j in joints])
    # Capytaine's [radiating, influenced]: the force on i from the motion of j is A[j, i]
    Aq, Bq = J.T @ (A.T * mask) @ J, J.T @ (B.T * mask) @ J
    Z = -(omega**2) * (about.rigid_mass + Aq) + 1j * omega * (Bq + c) + about.restoring + k
    if impedance is not None:
        Z = Z + impedance
    return np.linalg.solve(Z, J.T @ X)


def mooring_impedance(spec: DeviceSpec, body: str, point, stiffness, damping, omega: float) -> np.ndarray:
    """A mooring matrix in the joints' coordinates: J_p^T (K + i omega C) J_p.

    Parameters
    ----------
    spec
        The device file, read.
    body
        The moored body's name.
    point
        The still-water point [m] the matrices are about (a planar joint's origin: J_p is then the joint's
        identity, at any q).
    stiffness, damping
        6 x 6 [N/m, N, N.m/rad], [N.s/m, N.s, N.m.s/rad], as the MooringMatrix block's.
    omega
        The frequency [rad/s].

    Returns
    -------
    numpy.ndarray
        joints x joints, complex; J_p the point's Jacobian at q = 0.
    """
    Jp = jacobian(spec, body, point)
    return Jp.T @ (np.asarray(stiffness) + 1j * omega * np.asarray(damping)) @ Jp


# -- the generated modules ----------------------------------------------------------------------------------


def _joint_parameters(joint):
    pos, rate = joint.units[:2]
    force = joint.units[3]
    stiff, damp = ("N/m", "N.s/m") if joint.type == "prismatic" else ("N.m/rad", "N.m.s/rad")
    params = [
        _param(
            joint.name + "_k",
            joint.stiffness,
            stiff,
            "Spring stiffness on joint %s (added to the hydrostatics)" % joint.name,
            0.0,
        ),
        _param(
            joint.name + "_c",
            joint.damping,
            damp,
            "Linear damping on joint %s (%s per %s)" % (joint.name, force, rate),
            0.0,
        ),
        _param(
            joint.name + "_0", 0.0, pos, "Initial value of %s at t = 0 (from the still-water equilibrium)" % joint.name
        ),
        _param(joint.name + "_rate0", 0.0, rate, "Initial rate of %s at t = 0" % joint.name),
    ]
    if joint.limit is not None:
        params.append(
            _param(
                joint.name + "_limit",
                joint.limit,
                pos,
                "Travel limit |%s| <= %s_limit (an inelastic stop)" % (joint.name, joint.name),
                0.0,
                exclusive_min=True,
            )
        )
    return params


def _joint_description(joint) -> str:
    """The FMU's description of a joint's coordinate: a one-DOF joint's slide or turn, a floating joint's DOF."""
    if joint.floating:
        body = joint.child.split(".")[0]
        return "Joint %s: %s of body %s at %s (joint %s)" % (
            joint.name,
            joint.name[len(joint.floating) + 1 :],
            body,
            "[%g, %g, %g] m" % tuple(joint.origin),
            joint.floating,
        )
    return "Joint %s: %s of %s relative to %s" % (
        joint.name,
        "slide" if joint.type == "prismatic" else "turn",
        joint.child,
        joint.parent,
    )


def _param(name, start, unit, description, minimum=None, exclusive_min=False, kind="Real"):
    return {
        "name": name,
        "start": start,
        "unit": unit,
        "min": minimum,
        "max": None,
        "exclusive_min": exclusive_min,
        "description": description,
        "type": kind,
    }


def chain_metadata(data: DeviceData, at_q: bool = False) -> dict:
    """The device's metadata in the form of a chain's (wecphys.chain, blocks/chain_buoy.py); at_q: the chain is
    evaluated at q (its excitation inputs and body outputs name their body DOF: `dof`, an index into the DOFs)."""
    spec = data.spec
    joints, inputs, params = [], [], []
    for joint in spec.joints:
        params += _joint_parameters(joint)
        joints.append(
            {
                "name": joint.name,
                "type": joint.type,
                "description": _joint_description(joint),
                "rate": joint.name + "_rate",
                "acceleration": joint.name + "_acc",
                "units": list(joint.units),
                "start_position": joint.name + "_0",
                "start_rate": joint.name + "_rate0",
                "stiffness": joint.name + "_k",
                "damping": joint.name + "_c",
                "limit": joint.name + "_limit" if joint.limit is not None else None,
                "radiation_output": "F_rad_" + joint.name,
            }
        )
    for index, (d, row) in enumerate(zip(data.dofs, data.J)):
        unit = dof_unit(d)[1]
        inputs.append(
            {
                "name": "F_exc_" + output_name(d),
                "gains": [[k, float(g)] for k, g in enumerate(row) if abs(g) > 1e-12],
                **({"dof": index} if at_q else {}),
                "unit": unit,
                "description": "Wave excitation %s on body %s, DOF %s (from the device's wave FMU)"
                % ("force" if unit == "N" else "moment", d.split("__")[0], d.split("__")[1]),
            }
        )
    for k, joint in enumerate(spec.joints):
        if joint.floating:  # a floating joint's DOF: a mooring's force on the body, as it pushes
            inputs.append(
                {
                    "name": "F_" + joint.name,
                    "gains": [[k, 1.0]],
                    "unit": joint.units[3],
                    "description": "%s on the body along %s, at the joint's origin (a mooring's: MooringMatrix)"
                    % ("Force" if joint.type == "prismatic" else "Moment", joint.name),
                }
            )
            continue
        inputs.append(
            {
                "name": "F_pto_" + joint.name,
                "gains": [[k, -1.0]],
                "unit": joint.units[3],
                "description": "PTO reaction on joint %s (opposes a positive %s)" % (joint.name, joint.name),
            }
        )
    if drag_terms(data):
        params.append(
            _param(
                "quad_drag",
                True,
                "",
                "Quadratic viscous drag 0.5 rho Cd A |v| v on the body DOFs the "
                "device file gives (WEC-Sim's quadDrag; false: none)",
                kind="Boolean",
            )
        )
    if spec.b2b:
        params.append(
            _param(
                "b2b",
                True,
                "",
                "Body-to-body hydrodynamic interaction (false: each body radiates as if alone, WEC-Sim's default)",
                kind="Boolean",
            )
        )
    body_outputs = [
        {
            "name": output_name(d),
            "unit": dof_unit(d)[0],
            "gains": [[k, float(g)] for k, g in enumerate(row) if abs(g) > 1e-12],
            **({"dof": index} if at_q else {}),
            "description": "Body %s's %s from its still-water position (%s)"
            % (
                d.split("__")[0],
                d.split("__")[1].lower(),
                "its reference point's travel or its angle, at q" if at_q else "linear: J q",
            ),
        }
        for index, (d, row) in enumerate(zip(data.dofs, data.J))
    ]
    return {
        "name": spec.name,
        "description": spec.description,
        "parameters": params,
        "joints": joints,
        "inputs": inputs,
        "body_outputs": body_outputs,
        "max_substep": max_substep(data),
        "hydro": {
            "device": spec.name,
            "source": data.source,
            "fits": {
                ("%s%s" % (k, "" if b2b else " (b2b off)")): v
                for b2b in data.radiation
                for k, v in data.radiation[b2b]["fits"].items()
            },
            "notes": data.notes,
            "warnings": data.warnings,
        },
    }


#: the device's RK4 sub-step keeps |lambda h| <= SUBSTEP_LAMBDA_H for its fastest pole or mode (RK4's relative error
#: per step then ~ (lambda h)^5 / 120 < 1e-5), at most MAX_DEVICE_SUBSTEP
SUBSTEP_LAMBDA_H = 0.25
MAX_DEVICE_SUBSTEP = 0.1  # s


def max_substep(data: DeviceData) -> float:
    """The device's RK4 sub-step [s], from its fastest radiation pole and natural frequency (b2b on and off)."""
    fastest = 0.0
    stiffness = data.J.T @ data.stiffness @ data.J
    for b2b in data.radiation:
        A = data.radiation[b2b]["A"]
        if A.size:
            fastest = max(fastest, float(np.abs(np.linalg.eigvals(A)).max()))
        mass = _q_space(data, b2b)[0]
        fastest = max(fastest, float(np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(mass, stiffness))).max())))
    return min(MAX_DEVICE_SUBSTEP, SUBSTEP_LAMBDA_H / fastest) if fastest > 0 else MAX_DEVICE_SUBSTEP


def _drag_dofs(data: DeviceData) -> list[tuple[str, float]]:
    """[(a moved body DOF with drag, 0.5 rho Cd A [kg/m or kg.m2])]."""
    terms = []
    for dof in data.dofs:
        body, _, name = dof.partition("__")
        if name in data.spec.body(body).drag:
            cd, area = data.spec.body(body).drag[name]
            terms.append((dof, 0.5 * data.spec.rho * cd * area))
    return terms


def drag_terms(data: DeviceData) -> list:
    """[(the row of J of a moved body DOF, 0.5 rho Cd A [kg/m or kg.m2])] of the DOFs with drag."""
    return [([float(g) for g in data.J[data.dofs.index(dof)]], k) for dof, k in _drag_dofs(data)]


def _q_space(data, b2b):
    """(D + J^T A_inf J, the radiation state space with q' in and the joints' forces out) for b2b on or off."""
    J = data.J
    mask = data.interaction(b2b)
    mass = data.rigid_mass + J.T @ (data.added_mass_inf.T * mask) @ J
    r = data.radiation[b2b]
    return mass, {"A": r["A"].tolist(), "B": (r["B"] @ J).tolist(), "C": (J.T @ r["C"]).tolist()}


def _tuples(a):
    return tuple(tuple(float(x) for x in row) for row in np.asarray(a))


def generate_device_module(data: DeviceData, log=LOG.info, linearized: bool = False) -> str:
    """Source of the device's dynamics module: with and without body-to-body interaction (the `b2b` parameter
    picks), linear springs, radiation states, and either the constant D + J^T A_inf J (a chain whose Jacobians and
    inertia do not depend on q: prismatic joints, a revolute joint about a body's reference point; or any chain
    when `linearized`, taken at q = 0) or the chain evaluated at q (devices.configuration)."""
    conf = None if linearized else configuration(data.spec, data.dofs)
    if conf is not None and conf.varies():
        for dof in conf.uncovered:
            data.notes.append(
                "the joints move %s away from q = 0, which the BEM data do not cover: its hydrodynamics are left out"
                % dof
            )
            log("  %s: %s" % (data.spec.name, data.notes[-1]))
        return _configuration_module(data, conf)
    meta = chain_metadata(data)
    names = tuple(p["name"] for p in meta["parameters"])
    n = len(data.spec.joints)
    springs = tuple(names.index(j.name + "_k") for j in data.spec.joints)
    variants = {b2b: _q_space(data, b2b) for b2b in data.radiation}
    stiffness = data.J.T @ data.stiffness @ data.J
    return "\n".join(
        [
            '"""Dynamics of device %s, generated by orchestrator.devices.model from its chain and BEM data: do not edit."""'
            % data.spec.name,
            "",
            "CHAIN = %s" % pprint.pformat(meta, sort_dicts=False, width=110),
            "PARAMETERS = %r" % (names,),
            "#: J: the moved body DOFs %s per unit joint rate" % (data.dofs,),
            "JACOBIAN = %r" % (_tuples(data.J),),
            "#: D + J^T A_inf J [kg, kg.m2] with body-to-body interaction (True) and without (False)",
            "MASS = {%s}" % ", ".join("%r: %r" % (b2b, _tuples(v[0])) for b2b, v in variants.items()),
            "#: J^T C_hs J: hydrostatics and gravity in the joints [N/m, N.m/rad]",
            "HYDROSTATIC = %r" % (_tuples(stiffness),),
            "#: radiation memory: x' = A x + B q', F_rad = C x (per joint), with and without interaction",
            "RADIATION = {%s}"
            % ",\n             ".join("%r: %s" % (b2b, pprint.pformat(v[1], width=100)) for b2b, v in variants.items()),
            "_SPRINGS = %r" % (springs,),
            "#: the b2b parameter's index (-1: the device models no interaction)",
            "_B2B = %d" % (names.index("b2b") if "b2b" in names else -1),
            "#: quadratic drag: (J row of a moved body DOF, 0.5 rho Cd A), on when p[_DRAG] is true",
            "DRAG = %r" % (tuple((tuple(row), k) for row, k in drag_terms(data)),),
            "_DRAG = %d" % (names.index("quad_drag") if "quad_drag" in names else -1),
            "",
            "",
            "def _b2b(p):",
            "    return _B2B >= 0 and p[_B2B] != 0.0",
            "",
            "",
            "def radiation(p):",
            "    return RADIATION[_b2b(p)]",
            "",
            "",
            "def linear(p):",
            '    """Linear time-invariant unless the quadratic drag is on (the integrator may then take exact steps)."""',
            "    return not (DRAG and p[_DRAG] != 0.0)",
            "",
            "",
            "def mass_matrix(q, p):",
            '    """D + J^T A_inf J [kg, kg.m2]: constant (linear hydrodynamics about the equilibrium)."""',
            "    return MASS[_b2b(p)]",
            "",
            "",
            "def coriolis_matrix(q, qd, p):",
            '    """Zero: the chain is taken at q = 0 (linear hydrodynamics)."""',
            "    return %r" % (tuple((0.0,) * n for _ in range(n)),),
            "",
            "",
            *spring_functions(n, "J^T C_hs J"),
            "def _drag(qd, p):",
            '    """The joints\' drag forces J^T (k |v| v) [N, N.m] (zero when off or none)."""',
            "    forces = [0.0] * %d" % n,
            "    if DRAG and p[_DRAG] != 0.0:",
            "        for row, k in DRAG:",
            "            v = sum(g * x for g, x in zip(row, qd))",
            "            for j, g in enumerate(row):",
            "                forces[j] += g * k * abs(v) * v",
            "    return forces",
            "",
            "",
            "def dissipation(q, qd, p):",
            '    """The power [W] the drag takes from the bodies."""',
            "    return sum(f * v for f, v in zip(_drag(qd, p), qd))",
            "",
            "",
            "def bias_terms(q, qd, p):",
            "    return potential_gradient(q, p)",
            "",
            "",
            "def dynamics_terms(q, qd, p):",
            "    if DRAG:",
            "        return MASS[_b2b(p)], tuple(a + b for a, b in zip(potential_gradient(q, p), _drag(qd, p)))",
            "    return MASS[_b2b(p)], potential_gradient(q, p)",
            "",
        ]
    )


def _configuration_module(data: DeviceData, conf: Configuration) -> str:
    """Source of the dynamics module of a device evaluated at q: D(q) + J_h^T A_inf J_h, C(q, q') q' + J_h^T A_inf
    J_h' q' + (dX/dq)^T C_hs X(q), the excitation and the radiation memory on the body DOFs through J_h(q)^T
    (wecphys.chain takes the DOF inputs and the radiation through hydro_jacobian)."""
    from ..chains.derive import _c_function, _function

    meta = chain_metadata(data, at_q=True)
    names = tuple(p["name"] for p in meta["parameters"])
    n, m = len(data.spec.joints), len(data.dofs)
    qn, qdn = [str(x) for x in conf.q], [str(x) for x in conf.qd]
    flat = [*conf.rigid_mass, *conf.rigid_bias, *conf.jacobian, *conf.jacobian_rate, *conf.displacement_jacobian]
    added = {b2b: data.added_mass_inf.T * data.interaction(b2b) for b2b in data.radiation}
    radiation = {
        b2b: {"A": r["A"].tolist(), "B": r["B"].tolist(), "C": r["C"].tolist()} for b2b, r in data.radiation.items()
    }
    drag = tuple((data.dofs.index(d), k) for d, k in _drag_dofs(data))
    c_source = "\n\n".join(
        [
            _c_function(
                "static void configuration(const double *q, const double *qd, double *out)",
                [("q", qn), ("qd", qdn)],
                [("out", flat)],
                "D(q), C(q, q') q', J_h(q), J_h' q', dX/dq, flat (rows): the chain at q.",
            ),
            _c_function(
                "void chain_hydro_jacobian(const double *q, const double *p, double *J)",
                [("q", qn), ("p", [])],
                [("J", list(conf.jacobian))],
                "J_h(q), rows: the body DOFs' velocities per joint rate.",
            ),
            _c_function(
                "void chain_displacement(const double *q, const double *p, double *X)",
                [("q", qn), ("p", [])],
                [("X", list(conf.displacement))],
                "X(q): the body DOFs' displacement from the still-water pose [m, rad].",
            ),
        ]
    )
    return "\n".join(
        [
            '"""Dynamics of device %s at its configuration q, generated by orchestrator.devices.model from its chain '
            'and BEM data: do not edit."""' % data.spec.name,
            "import math",
            "",
            "CHAIN = %s" % pprint.pformat(meta, sort_dicts=False, width=110),
            "PARAMETERS = %r" % (names,),
            "N, DOFS = %d, %r" % (n, tuple(data.dofs)),
            "#: A_inf of the body DOFs, force per acceleration [kg, kg.m, kg.m2], with interaction (True) and without",
            "ADDED_MASS = {%s}" % ", ".join("%r: %r" % (b2b, _tuples(a)) for b2b, a in added.items()),
            "#: C_hs of the body DOFs, gravity included [N/m, N, N.m/rad]",
            "STIFFNESS = %r" % (_tuples(data.stiffness),),
            "#: radiation memory of the body DOFs: x' = A x + B v, F_rad = C x (v = J_h(q) q'; per joint J_h^T F_rad)",
            "RADIATION = {%s}"
            % ",\n             ".join("%r: %s" % (b2b, pprint.pformat(v, width=100)) for b2b, v in radiation.items()),
            "_SPRINGS = %r" % (tuple(names.index(j.name + "_k") for j in data.spec.joints),),
            "_B2B = %d" % (names.index("b2b") if "b2b" in names else -1),
            "#: quadratic drag: (body DOF index, 0.5 rho Cd A), on when p[_DRAG] is true",
            "DRAG = %r" % (drag,),
            "_DRAG = %d" % (names.index("quad_drag") if "quad_drag" in names else -1),
            "#: the C of the three generated functions below (orchestrator.ctarget.models builds the C FMU on them)",
            "C_CONFIGURATION = %r" % c_source,
            "",
            "",
            _function(
                "_configuration",
                ["q", "qd"],
                [("q", qn), ("qd", qdn)],
                flat,
                "vector",
                "D(q), C(q, q') q', J_h(q), J_h' q', dX/dq, flat (rows): the chain at q.",
            ),
            "",
            "",
            _function(
                "hydro_jacobian",
                ["q", "p"],
                [("q", qn)],
                list(conf.jacobian),
                (m, n),
                "J_h(q): the body DOFs' velocities per joint rate [m/s, rad/s], rows %s." % (tuple(data.dofs),),
            ),
            "",
            "",
            _function(
                "displacement",
                ["q", "p"],
                [("q", qn)],
                list(conf.displacement),
                "vector",
                "X(q): the body DOFs' displacement from the still-water pose [m, rad].",
            ),
            "",
            "",
            _CONFIGURATION_FUNCTIONS.replace("@N@", str(n))
            .replace("@M@", str(m))
            .replace("@J@", str(n * n + n))
            .replace("@JDQ@", str(n * n + n + m * n))
            .replace("@G@", str(n * n + n + m * n + m)),
        ]
    )


#: the functions of a device module at q over its generated _configuration (the C target has their C twins)
_CONFIGURATION_FUNCTIONS = '''def _b2b(p):
    return _B2B >= 0 and p[_B2B] != 0.0


def radiation(p):
    return RADIATION[_b2b(p)]


def linear(p):
    """False: the chain turns (D and J_h depend on q)."""
    return False


def _drag_forces(J, qd, p):
    """The body DOFs' drag forces k |v| v [N, N.m] (zero when off or none)."""
    forces = [0.0] * @M@
    if DRAG and p[_DRAG] != 0.0:
        for r, k in DRAG:
            v = sum(g * x for g, x in zip(J[r], qd))
            forces[r] = k * abs(v) * v
    return forces


def _terms(q, qd, p):
    """(D(q) + J_h^T A_inf J_h, C q' + J_h^T (A_inf J_h' q' + C_hs X + drag) + K q, the rows of J_h)."""
    c = _configuration(q, qd)
    J = [c[@J@ + r * @N@:@J@ + (r + 1) * @N@] for r in range(@M@)]
    G = [c[@G@ + r * @N@:@G@ + (r + 1) * @N@] for r in range(@M@)]
    X = displacement(q, p)
    A = ADDED_MASS[_b2b(p)]
    AJ = [[sum(A[r][s] * J[s][j] for s in range(@M@)) for j in range(@N@)] for r in range(@M@)]
    mass = tuple(tuple(c[i * @N@ + j] + sum(J[r][i] * AJ[r][j] for r in range(@M@)) for j in range(@N@))
                 for i in range(@N@))
    inertial = [sum(A[r][s] * c[@JDQ@ + s] for s in range(@M@)) for r in range(@M@)]
    drag = _drag_forces(J, qd, p)
    restoring = [sum(STIFFNESS[r][s] * X[s] for s in range(@M@)) for r in range(@M@)]
    bias = tuple(c[@N@ * @N@ + i] + sum(J[r][i] * (inertial[r] + drag[r]) + G[r][i] * restoring[r] for r in range(@M@))
                 + p[_SPRINGS[i]] * q[i] for i in range(@N@))
    return mass, bias, J


def mass_matrix(q, p):
    """D(q) + J_h^T A_inf J_h [kg, kg.m, kg.m2]."""
    return _terms(q, [0.0] * @N@, p)[0]


def potential(q, p):
    """X^T C_hs X / 2 + the joints' springs [J]."""
    X = displacement(q, p)
    return 0.5 * (sum(X[r] * STIFFNESS[r][s] * X[s] for r in range(@M@) for s in range(@M@))
                  + sum(p[_SPRINGS[i]] * q[i] * q[i] for i in range(@N@)))


def potential_gradient(q, p):
    """(dX/dq)^T C_hs X + K q [N, N.m]."""
    return _terms(q, [0.0] * @N@, p)[1]


def dissipation(q, qd, p):
    """The power [W] the drag takes from the bodies."""
    J = hydro_jacobian(q, p)
    return sum(f * sum(g * x for g, x in zip(row, qd)) for f, row in zip(_drag_forces(J, qd, p), J))


def bias_terms(q, qd, p):
    return _terms(q, qd, p)[1]


def dynamics_terms(q, qd, p):
    mass, bias, _ = _terms(q, qd, p)
    return mass, bias
'''


def default_period(omegas) -> float:
    """8 s (WEC-Sim's regular waves) when inside the band omegas [rad/s], else the band's geometric middle [s]."""
    lo, hi = float(omegas[0]), float(omegas[-1])
    return 8.0 if lo <= 2 * math.pi / 8.0 <= hi else 2 * math.pi / math.sqrt(lo * hi)


def generate_excitation_module(data: DeviceData) -> str:
    """Source of the device's excitation data module, for its wave FMUs (the moved body DOFs)."""
    waves = data.omegas <= data.wave_omegas[-1] * (1 + 1e-12)
    outputs = {
        d: ("F_exc_" + output_name(d), dof_unit(d)[1], "Wave excitation on body %s, DOF %s" % tuple(d.split("__")))
        for d in data.dofs
    }
    X = {d: tuple((float(x.real), float(x.imag)) for x in data.excitation[waves, k]) for k, d in enumerate(data.dofs)}
    depth = data.spec.water_depth
    return "\n".join(
        [
            '"""Excitation of device %s per unit wave amplitude, generated by orchestrator.devices.model from its BEM '
            'data: do not edit. X(omega) in N/m (N.m/m), e^{+i omega t} convention."""' % data.spec.name,
            "",
            "BODY = %r" % data.spec.name,
            "DOFS = %r" % (tuple(data.dofs),),
            "OUTPUTS = %s" % pprint.pformat(outputs, width=110, sort_dicts=False),
            "OMEGAS = %r" % (tuple(float(w) for w in data.omegas[waves]),),
            "#: the regular wave's default period [s]: WEC-Sim's 8 s, or the middle of the band when 8 s is outside it",
            "DEFAULT_PERIOD = %r" % default_period(data.omegas[waves]),
            "X = %s" % pprint.pformat(X, width=110, sort_dicts=False),
            "RHO, G = %r, %r" % (data.spec.rho, data.spec.g),
            "WATER_DEPTH = %s" % ("float('inf')" if math.isinf(depth) else repr(depth)),
            "",
        ]
    )
