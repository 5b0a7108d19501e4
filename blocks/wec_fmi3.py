"""The FMI 3.0 side of the blocks (pythonfmu3): the same blocks, exported as FMI 3.0.

`orchestrator build --fmi 3` bundles this module, with the slave scripts importing it in
place of wec_fmi; the physics (wecphys) and wec_common are the same files.
"""
from pythonfmu3 import DefaultExperiment, Fmi3Causality, Fmi3Slave, Fmi3Variability, Float64, Int32, Unit
from pythonfmu3.enums import Fmi3Initial, Fmi3Status

from wec_common import BASE_UNITS, BlockMixin

__all__ = ["CheckedSlave", "DefaultExperiment", "balance_loader_reference"]


def balance_loader_reference(namespace, local_namespace):
    """Nothing to balance: pythonfmu3's loader keeps the slave script's reference counts right
    (the FMI 2.0 side, wec_fmi.balance_loader_reference, makes up for pythonfmu 0.7's)."""


class CheckedSlave(BlockMixin, Fmi3Slave):
    """A slave whose variables carry units and whose parameters are range-checked."""
    ERROR, WARNING = Fmi3Status.error, Fmi3Status.warning

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._init_block()
        self._units = set()
        self.time = 0.0
        self._declare("time", "time", "s", "Simulation time")
        self.__init_time_tracking()

    def _declare(self, kind, name, unit, description, minimum=None, maximum=None):
        if kind == "counter":
            self.register_variable(Int32(name, causality=Fmi3Causality.output, variability=Fmi3Variability.discrete,
                                         initial=Fmi3Initial.exact, description=description))
            return
        if unit not in BASE_UNITS:
            raise ValueError("unit %r of %s is not in wec_common.BASE_UNITS" % (unit, name))
        if unit not in self._units:
            self._units.add(unit)
            self.register_units([Unit(unit, **BASE_UNITS[unit])])
        causality = {"parameter": Fmi3Causality.parameter, "input": Fmi3Causality.input,
                     "output": Fmi3Causality.output, "time": Fmi3Causality.independent}[kind]
        variability = Fmi3Variability.fixed if kind == "parameter" else Fmi3Variability.continuous
        extra = {"initial": Fmi3Initial.exact} if kind == "output" else {}
        self.register_variable(Float64(name, causality=causality, variability=variability, description=description,
                                       unit=unit, **extra))

    def __init_time_tracking(self):
        """Keep the independent variable `time` at the end of the last step."""
        step = self.do_step

        def do_step(current_time, step_size):
            self.time = current_time + step_size
            return step(current_time, step_size)
        self.do_step = do_step
