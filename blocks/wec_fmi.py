"""The FMI 2.0 side of the blocks (pythonfmu): variables with units, min and max.

Bundled into every FMI 2.0 FMU next to its slave script; standard library and pythonfmu only.
"""
import ctypes
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Boolean, DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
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
    """A slave whose variables carry units and whose parameters are range-checked.

    pythonfmu 0.7 turns an exception raised in any callback into fmi2Fatal (and releases the
    instance), a do_step that returns False into fmi2Discard, and passes log messages to the host
    only when it instantiated with logging on (or set debug logging): it has no way to return
    fmi2Error. So what FMI calls an error (a parameter out of range, a forbidden set) is refused
    here by logging an error and raising, which the host sees as fmi2Fatal.
    """
    ERROR, WARNING = Fmi2Status.error, Fmi2Status.warning

    def __init__(self, **kwargs):
        self._integer_ranges, self._files = {}, set()
        super().__init__(**kwargs)
        self._init_block()
        self._real_vars = None

    def _declare(self, kind, name, unit, description, minimum=None, maximum=None, calculated=False):
        if kind == "counter":
            self.register_variable(Integer(name, causality=Fmi2Causality.output, variability=Fmi2Variability.discrete,
                                           initial=Fmi2Initial.exact, description=description))
            return
        if kind == "boolean":
            self.register_variable(Boolean(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                                           description=description))
            return
        if kind == "integer":
            self.register_variable(Integer(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                                           description=description))
            self._integer_ranges[name] = (minimum, maximum)
            return
        if kind in ("string", "file"):
            self.register_variable(String(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                                          description=description))
            if kind == "file":
                self._files.add(name)
            return
        causality = {"parameter": Fmi2Causality.parameter, "input": Fmi2Causality.input,
                     "output": Fmi2Causality.output}[kind]
        variability = Fmi2Variability.fixed if kind == "parameter" else Fmi2Variability.continuous
        extra = {}
        if kind == "output":
            extra["initial"] = Fmi2Initial.calculated if calculated else Fmi2Initial.exact
        self.register_variable(UnitReal(name, unit, minimum, maximum, causality=causality, variability=variability,
                                        description=description, **extra))

    def _real_access(self):
        """{value reference: (getter, setter, name, is an input)} of the Real variables, built on first use."""
        if self._real_vars is None:
            self._real_vars = {vr: (v.getter, v.setter, v.name, v.causality == Fmi2Causality.input)
                               for vr, v in self.vars.items() if isinstance(v, Real)}
        return self._real_vars

    def get_real(self, vrs):
        """Fast path of Fmi2Slave.get_real (called at every step); same result and errors."""
        if self.inputs_pending:
            self._follow_inputs()
        access = self._real_access()
        try:
            return [access[vr][0]() for vr in vrs]
        except KeyError:
            return super().get_real(vrs)

    def set_real(self, vrs, values):
        """Fast path of Fmi2Slave.set_real, with the checks of BlockMixin._host_sets."""
        access = self._real_access()
        try:
            entries = [access[vr] for vr in vrs]
        except KeyError:
            return super().set_real(vrs, values)
        if not (self.initialized and all(e[3] for e in entries)):   # the usual case, inputs while stepping, is fine
            self._host_sets([e[2] for e in entries])
        for entry, value in zip(entries, values):
            entry[1](value)
        if self.initialized:
            self.inputs_pending = True

    def step_refused(self, message):
        """What do_step returns when it cannot step: fmi2Discard (pythonfmu 0.7 has no fmi2Error for
        it), with the reason in the log at error level."""
        self.log(message, self.ERROR)
        return False

    def set_boolean(self, vrs, values):
        self._host_sets([self.vars[vr].name for vr in vrs if vr in self.vars])
        super().set_boolean(vrs, values)

    def set_integer(self, vrs, values):
        self._host_sets([self.vars[vr].name for vr in vrs if vr in self.vars])
        super().set_integer(vrs, values)

    def set_string(self, vrs, values):
        self._host_sets([self.vars[vr].name for vr in vrs if vr in self.vars])
        super().set_string(vrs, values)

    def to_xml(self, model_options=None):
        root = super().to_xml({} if model_options is None else model_options)
        used = sorted({v.unit for v in self.vars.values() if isinstance(v, UnitReal)})
        definitions = Element("UnitDefinitions")
        for unit in used:
            node = SubElement(definitions, "Unit", {"name": unit})
            exponents = BASE_UNITS[unit]
            SubElement(node, "BaseUnit", {k: str(v) for k, v in exponents.items()})
        root.insert(list(root).index(root.find("CoSimulation")) + 1, definitions)
        for node in root.find("ModelVariables"):
            child = node[0]
            if node.get("name") in self._integer_ranges:
                for key, value in zip(("min", "max"), self._integer_ranges[node.get("name")]):
                    if value is not None:
                        child.set(key, str(int(value)))
            if node.get("name") in self._files:
                child.set("declaredType", "File")
        if self._files:
            types = Element("TypeDefinitions")
            SubElement(SubElement(types, "SimpleType", {"name": "File", "description": "A file path"}), "String")
            root.insert(list(root).index(definitions) + 1, types)
        elements = self.annotation_elements()   # once: a chain's linearizes its dynamics
        if elements:
            vendor = Element("VendorAnnotations")
            tool = SubElement(SubElement(vendor, "Tool", {"name": self.ANNOTATION}), self.ANNOTATION_WRAPPER)
            for tag, attributes in elements:
                SubElement(tool, tag, attributes)
            root.insert(list(root).index(root.find("ModelVariables")), vendor)
        self._write_model_structure(root)
        return root

    def _write_model_structure(self, root):
        """Outputs with their direct dependencies on inputs (none for outputs of the state), and the
        outputs computed at initialization as initial unknowns."""
        structure = root.find("ModelStructure")
        for child in list(structure):
            structure.remove(child)
        variables = list(self.vars.values())
        index = {v.name: i + 1 for i, v in enumerate(variables)}
        outputs = [v for v in variables if v.causality == Fmi2Causality.output]
        if outputs:
            node = SubElement(structure, "Outputs")
            for v in outputs:
                deps = " ".join(str(index[n]) for n in self.dependencies[v.name])
                SubElement(node, "Unknown", {"index": str(index[v.name]), "dependencies": deps})
        calculated = [v for v in outputs if v.initial == Fmi2Initial.calculated]
        if calculated:
            node = SubElement(structure, "InitialUnknowns")
            for v in calculated:
                SubElement(node, "Unknown", {"index": str(index[v.name])})
