"""Buoy FMUs from kinematic chains and floating bodies: the slave behind Buoy1DoF, Buoy2DoF,
Buoy3DoF, PaperCylinderBuoy, ...

`orchestrator build` writes, per chain file or body file, a short script that subclasses ChainBuoy
with the generated dynamics module; nothing here is specific to one chain or body. A body's module
adds radiation memory (RADIATION), integrated with the motion (wecphys.chain).
"""
from typing import Any

from wec_fmi import CheckedSlave, DefaultExperiment
from wecphys.chain import MAX_SUBSTEPS_PER_STEP, MIN_SUBSTEP, MIN_TRAVEL, ChainDynamics


class ChainBuoy(CheckedSlave):
    """Parameters, inputs and outputs come from the chain's metadata (model.CHAIN)."""
    dynamics: ChainDynamics   # made at initialization
    author = "wec-fmu"
    model: Any = None  # the generated dynamics module, set by the per-chain subclass
    step_publishes_outputs = True   # step() takes the inputs as they are and publishes every output
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        chain = self.model.CHAIN
        self.description = chain["description"]
        self.data_notes = tuple(chain.get("hydro", {}).get("warnings", ()))
        limits = {j["limit"] for j in chain["joints"] if j["limit"]}
        for p in chain["parameters"]:
            if p.get("type") == "Boolean":
                self.boolean_parameter(p["name"], p["start"], p["description"])
            elif p["name"] in limits and (p["min"] is None or p["min"] < MIN_TRAVEL):   # a travel of at least MIN_TRAVEL
                self.parameter(p["name"], p["start"], p["unit"], p["description"], MIN_TRAVEL, p["max"])
            else:
                self.parameter(p["name"], p["start"], p["unit"], p["description"], p["min"], p["max"],
                               p["exclusive_min"])
        self.parameter("max_substep", chain.get("max_substep", 1e-3), "s", "Longest internal sub-step (RK4; exact "
                       "for a linear body); a communication step is split into equal sub-steps no longer than this",
                       MIN_SUBSTEP)
        self._inputs = [inp["name"] for inp in chain["inputs"]]
        for inp in chain["inputs"]:
            self.input(inp["name"], inp["unit"], inp["description"])
        for j in chain["joints"]:
            pos, rate, acc = j["units"][:3]
            self.output(j["name"], pos, "%s (%s joint)" % (j["description"], j["type"]))
            self.output(j["rate"], rate, "Rate of %s: d%s/dt" % (j["name"], j["name"]))
            self.output(j["acceleration"], acc, "Acceleration of %s: d%s/dt, from the state and the inputs at the "
                        "same instant" % (j["name"], j["rate"]), depends_on=self._inputs)
        self.body_outputs = chain.get("body_outputs", [])   # a device's bodies: a DOF's motion, J q or X(q)
        for b in self.body_outputs:
            self.output(b["name"], b["unit"], b["description"])
        self.output("E_mech", "J", "Mechanical energy: kinetic + potential (springs, gravity, buoyancy)")
        for inp in chain["inputs"]:
            self.output("W_" + inp["name"], "J", "Work done on the buoy by input %s since the start" % inp["name"],
                        accumulated=True)
        self.output("E_damping", "J", "Energy dissipated by joint damping (and a device's quadratic drag) since the "
                    "start", accumulated=True)
        self.output("E_stop", "J", "Kinetic energy lost in stop impacts since the start", accumulated=True)
        self.counter("stop_hits", "Number of contacts with the travel limits")
        self.radiating = [j for j in chain["joints"] if j.get("radiation_output")] if getattr(
            self.model, "RADIATION", None) else []
        for j in self.radiating:
            self.output(j["radiation_output"], j["units"][3], "Radiation %s on the body from its memory, the "
                        "convolution of the impulse response with the rate of %s (A_inf is in the inertia)"
                        % ("force" if j["type"] == "prismatic" else "moment", j["name"]))
        #: (output name, joint index) of each radiation force output
        self._radiation_outputs = [(j["radiation_output"], chain["joints"].index(j)) for j in self.radiating]
        if self.radiating:
            self.output("E_rad", "J", "Work of the body against the radiation force since the start (radiated "
                        "away, and held in the radiation memory)", accumulated=True)
        self.energy_books = {"work": ["W_%s:%s" % (inp["name"], inp["name"]) for inp in chain["inputs"]],
                             "stored": ["E_mech"],
                             "dissipated": ["E_damping", "E_stop"] + (["E_rad"] if self.radiating else [])}
        if any(j["limit"] for j in chain["joints"]):
            self.output("t_event", "s", "Time of the first stop contact in the last step (where a rate jumps), or the "
                        "end of the step when there was none; declared in the model description's annotations")
            self.event_time_output = "t_event"

    def annotation_elements(self):
        """The chain's linearization at the default parameters and start state for a master's step guard: Joints
        (each joint's position and rate outputs, D, K and the joints' damping, row-major) and a Force per input (the
        joints it acts on and the gains)."""
        chain = self.model.CHAIN
        D, K, C = self._new_dynamics().linearization()
        joints = {"positions": " ".join(j["name"] for j in chain["joints"]),
                  "rates": " ".join(j["rate"] for j in chain["joints"])}
        joints.update({key: " ".join(repr(x) for row in matrix for x in row)
                       for key, matrix in (("mass", D), ("stiffness", K), ("damping", C))})
        forces = [("Force", {"input": inp["name"],
                             "gains": " ".join("%d %r" % (int(j), float(g)) for j, g in
                                               (inp["gains"] if "gains" in inp else [(inp["joint"], inp["gain"])]))})
                  for inp in chain["inputs"]]
        return super().annotation_elements() + [("Joints", joints)] + forces

    def _new_dynamics(self):
        params = {p["name"]: getattr(self, p["name"]) for p in self.model.CHAIN["parameters"]}
        return ChainDynamics(self.model, params, self.max_substep)

    def initialize(self):
        for j in self.model.CHAIN["joints"]:
            if j["limit"] and abs(getattr(self, j["start_position"])) > getattr(self, j["limit"]):
                self.refuse("%s: |%s| = %g exceeds the travel limit %s = %g"
                            % (self.instance_name, j["start_position"], abs(getattr(self, j["start_position"])),
                               j["limit"], getattr(self, j["limit"])))
        self.dynamics = self._new_dynamics()
        self.inputs_changed()
        self._publish()
        self.t_event = self.start_time

    def internal_state(self):
        return self.dynamics.state()

    def restore_internal_state(self, data):
        self.dynamics = self._new_dynamics()
        self.dynamics.restore(data)
        self._publish()

    def inputs_changed(self):
        d = self.dynamics
        d.settle_accelerations([getattr(self, name) for name in self._inputs])
        for j, qdd in zip(self.model.CHAIN["joints"], d.qdd):
            setattr(self, j["acceleration"], qdd)

    def _publish(self):
        d = self.dynamics
        for j, q, qd, qdd in zip(self.model.CHAIN["joints"], d.q, d.qd, d.qdd):
            setattr(self, j["name"], q)
            setattr(self, j["rate"], qd)
            setattr(self, j["acceleration"], qdd)
        if self.body_outputs and "dof" in self.body_outputs[0]:   # a device at q: X(q)
            X = self.model.displacement(d.q, d.p)
            for b in self.body_outputs:
                setattr(self, b["name"], X[b["dof"]])
        for b in self.body_outputs:
            if "dof" not in b:
                setattr(self, b["name"], sum(g * d.q[j] for j, g in b["gains"]))
        self.E_mech = d.mechanical_energy()
        for name, w in zip(self._inputs, d.work):
            setattr(self, "W_" + name, w)
        self.E_damping, self.E_stop, self.stop_hits = d.damping_loss, d.stop_loss, d.stop_hits
        if self.radiating:
            forces = d.radiation_force()
            for name, k in self._radiation_outputs:
                setattr(self, name, forces[k])
            self.E_rad = d.radiated

    def do_step(self, current_time, step_size):
        if step_size > MAX_SUBSTEPS_PER_STEP * self.max_substep:
            return self.step_refused("%s: a step of %g s needs more than %d sub-steps of max_substep = %g s; take "
                                     "shorter communication steps" % (self.instance_name, step_size,
                                                                      MAX_SUBSTEPS_PER_STEP, self.max_substep))
        return super().do_step(current_time, step_size)

    def step(self, current_time, step_size):
        impact = self.dynamics.advance([getattr(self, name) for name in self._inputs], step_size)
        self._publish()
        if self.event_time_output:
            self.t_event = current_time + (step_size if impact is None else impact)
