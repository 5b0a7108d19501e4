"""Buoy FMUs from kinematic chains: the slave behind Buoy1DoF, Buoy2DoF, Buoy3DoF, ...

`orchestrator build` writes, per chain, a two-line script that subclasses ChainBuoy
with the chain's generated dynamics module; nothing here is specific to one chain.
"""
import math

from wec_fmi import CheckedSlave
from wecphys.chain import ChainDynamics


class ChainBuoy(CheckedSlave):
    """Parameters, inputs and outputs come from the chain's metadata (model.CHAIN)."""
    author = "wec-fmu"
    model = None  # the generated dynamics module, set by the per-chain subclass

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        chain = self.model.CHAIN
        self.description = chain["description"]
        for p in chain["parameters"]:
            self.parameter(p["name"], p["start"], p["unit"], p["description"], p["min"], p["max"],
                           p["exclusive_min"])
        self.parameter("max_substep", 1e-3, "s", "Longest internal RK4 sub-step; a communication step is split "
                       "into equal sub-steps no longer than this", 0.0, exclusive_min=True)
        for inp in chain["inputs"]:
            self.input(inp["name"], inp["unit"], inp["description"])
        for j in chain["joints"]:
            pos, rate, acc = j["units"][:3]
            self.output(j["name"], pos, "%s (%s joint)" % (j["description"], j["type"]))
            self.output(j["rate"], rate, "Rate of %s: d%s/dt" % (j["name"], j["name"]))
            self.output(j["acceleration"], acc, "Acceleration of %s: d%s/dt" % (j["name"], j["rate"]))
        self.output("E_mech", "J", "Mechanical energy: kinetic + potential (springs, gravity, buoyancy)")
        for inp in chain["inputs"]:
            self.output("W_" + inp["name"], "J", "Work done on the buoy by input %s since the start" % inp["name"])
        self.output("E_damping", "J", "Energy dissipated by joint damping since the start")
        self.output("E_stop", "J", "Kinetic energy lost in stop impacts since the start")
        self.counter("stop_hits", "Number of contacts with the travel limits")
        self.dynamics = None
        self._inputs = [inp["name"] for inp in chain["inputs"]]

    def exit_initialization_mode(self):
        self.check_parameters()
        for j in self.model.CHAIN["joints"]:
            if j["limit"] and abs(getattr(self, j["start_position"])) > getattr(self, j["limit"]):
                self.refuse("%s: |%s| = %g exceeds the travel limit %s = %g"
                            % (self.instance_name, j["start_position"], abs(getattr(self, j["start_position"])),
                               j["limit"], getattr(self, j["limit"])))
        params = {p["name"]: getattr(self, p["name"]) for p in self.model.CHAIN["parameters"]}
        self.dynamics = ChainDynamics(self.model, params, self.max_substep)
        self.dynamics.settle_accelerations([getattr(self, name) for name in self._inputs])
        self._publish()

    def internal_state(self):
        return {} if self.dynamics is None else self.dynamics.state()

    def restore_internal_state(self, data):
        if data:
            if self.dynamics is None:
                params = {p["name"]: getattr(self, p["name"]) for p in self.model.CHAIN["parameters"]}
                self.dynamics = ChainDynamics(self.model, params, self.max_substep)
            self.dynamics.restore(data)
            self._publish()

    def _publish(self):
        d = self.dynamics
        for j, q, qd, qdd in zip(self.model.CHAIN["joints"], d.q, d.qd, d.qdd):
            setattr(self, j["name"], q)
            setattr(self, j["rate"], qd)
            setattr(self, j["acceleration"], qdd)
        self.E_mech = d.mechanical_energy()
        for name, w in zip(self._inputs, d.work):
            setattr(self, "W_" + name, w)
        self.E_damping, self.E_stop, self.stop_hits = d.damping_loss, d.stop_loss, d.stop_hits

    def do_step(self, current_time, step_size):
        u = [getattr(self, name) for name in self._inputs]
        if not all(math.isfinite(x) for x in u):
            self.log("%s: non-finite input at t = %g s: %s" % (self.instance_name, current_time,
                                                                dict(zip(self._inputs, u))))
            return False
        self.dynamics.advance(u, step_size)
        self._publish()
        return True
