"""The FMI 2.0 side of the blocks (pythonfmu): variables with units, min and max.

Bundled into every FMI 2.0 FMU next to its slave script; standard library and pythonfmu only.
"""
import ctypes
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Initial, Fmi2Status

from wec_common import BASE_UNITS, BlockMixin

__all__ = ["CheckedSlave", "DefaultExperiment", "balance_loader_reference"]


class UnitReal(Real):
    """A Real variable that also writes unit, min and max to the model description."""

    def __init__(self, name, unit, minimum=None, maximum=None, **kwargs):
        super().__init__(name, **kwargs)
        if unit not in BASE_UNITS:
            raise ValueError("unit %r of %s is not in wec_fmi.BASE_UNITS" % (unit, name))
        self.unit, self.minimum, self.maximum = unit, minimum, maximum

    def to_xml(self):
        node = super().to_xml()
        real = node.find("Real")
        real.set("unit", self.unit)
        if self.minimum is not None:
            real.set("min", "%.16g" % self.minimum)
        if self.maximum is not None:
            real.set("max", "%.16g" % self.maximum)
        return node


def balance_loader_reference(namespace, local_namespace):
    """Give back the reference to a slave script's namespace that pythonfmu 0.7's loader takes away.

    Every slave script calls this at module level: `balance_loader_reference(globals(), locals())`.
    At every fmi2Instantiate, pythonfmu 0.7 (PySlaveInstance.cpp, findClass) executes the script
    again, with the module's namespace as globals and a fresh dict as locals, and then calls
    Py_DECREF on the namespace, whose reference it only borrowed (from PyModule_GetDict).
    Unbalanced, the namespace is freed at the first instantiation and its memory reused while
    the module still points at it (a crash at the second, or a corrupted heap). Run by that
    second execution (locals are not globals), this takes the reference the loader then drops:
    the count stays exact. Run at the module's import (locals are globals), it does nothing.
    """
    if local_namespace is not namespace:
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(namespace))


class CheckedSlave(BlockMixin, Fmi2Slave):
    """A slave whose variables carry units and whose parameters are range-checked."""
    ERROR, WARNING = Fmi2Status.error, Fmi2Status.warning

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._init_block()
        self._real_vars = None

    def _declare(self, kind, name, unit, description, minimum=None, maximum=None):
        if kind == "counter":
            self.register_variable(Integer(name, causality=Fmi2Causality.output, variability=Fmi2Variability.discrete,
                                           initial=Fmi2Initial.exact, description=description))
            return
        causality = {"parameter": Fmi2Causality.parameter, "input": Fmi2Causality.input,
                     "output": Fmi2Causality.output}[kind]
        variability = Fmi2Variability.fixed if kind == "parameter" else Fmi2Variability.continuous
        extra = {"initial": Fmi2Initial.exact} if kind == "output" else {}
        self.register_variable(UnitReal(name, unit, minimum, maximum, causality=causality, variability=variability,
                                        description=description, **extra))

    def _real_access(self):
        """{value reference: (getter, setter)} of the Real variables, built on first use."""
        if self._real_vars is None:
            self._real_vars = {vr: (v.getter, v.setter) for vr, v in self.vars.items() if isinstance(v, Real)}
        return self._real_vars

    def get_real(self, vrs):
        """Fast path of Fmi2Slave.get_real (called at every step); same result and errors."""
        access = self._real_access()
        try:
            return [access[vr][0]() for vr in vrs]
        except KeyError:
            return super().get_real(vrs)

    def set_real(self, vrs, values):
        """Fast path of Fmi2Slave.set_real."""
        access = self._real_access()
        try:
            for vr, value in zip(vrs, values):
                access[vr][1](value)
        except (KeyError, TypeError):
            super().set_real(vrs, values)

    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        used = sorted({v.unit for v in self.vars.values() if isinstance(v, UnitReal)})
        definitions = Element("UnitDefinitions")
        for unit in used:
            node = SubElement(definitions, "Unit", {"name": unit})
            exponents = BASE_UNITS[unit]
            SubElement(node, "BaseUnit", {k: str(v) for k, v in exponents.items()})
        root.insert(list(root).index(root.find("CoSimulation")) + 1, definitions)
        return root
