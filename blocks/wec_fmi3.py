"""The FMI 3.0 side of the blocks (pythonfmu3): the same blocks, exported as FMI 3.0.

`orchestrator build --fmi 3` bundles this module, with the slave scripts importing it in
place of wec_fmi; the physics (wecphys) and wec_common are the same files.
"""
from xml.etree.ElementTree import Element, SubElement

from pythonfmu3 import (
    Boolean,
    DefaultExperiment,
    Float64,
    Fmi3Causality,
    Fmi3Slave,
    Fmi3Variability,
    Int32,
    String,
    Unit,
)
from pythonfmu3.enums import Fmi3Initial, Fmi3Status
from pythonfmu3.fmi3slave import Fmi3StepResult
from wec_common import BASE_UNITS, BlockMixin

__all__ = ["CheckedSlave", "DefaultExperiment", "balance_loader_reference"]


def balance_loader_reference(namespace, local_namespace):
    """Nothing to balance: pythonfmu3's loader keeps the slave script's reference counts right
    (the FMI 2.0 side, wec_fmi.balance_loader_reference, makes up for pythonfmu 0.7's)."""


class CheckedSlave(BlockMixin, Fmi3Slave):
    """A slave whose variables carry units and whose parameters are range-checked.

    pythonfmu3 turns an exception raised in a callback into fmi3Fatal, lets do_step return a status
    (fmi3Error among them), and passes log messages to the host whatever its logging settings.
    """
    ERROR, WARNING = Fmi3Status.error, Fmi3Status.warning

    def __init__(self, **kwargs):
        self._integer_ranges, self._files = {}, set()
        super().__init__(**kwargs)
        # pythonfmu3 sets the instance's default_experiment to None, hiding the block's (its class attribute)
        self.default_experiment = getattr(type(self), "default_experiment", None)
        self._init_block()
        self._units = set()
        self.time = 0.0
        self._declare("time", "time", "s", "Simulation time")
        self.__init_time_tracking()

    def _declare(self, kind, name, unit, description, minimum=None, maximum=None, calculated=False):
        if kind == "counter":
            self.register_variable(Int32(name, causality=Fmi3Causality.output, variability=Fmi3Variability.discrete,
                                         initial=Fmi3Initial.exact, description=description))
            return
        if kind == "boolean":
            self.register_variable(Boolean(name, causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed,
                                           description=description))
            return
        if kind == "integer":
            self.register_variable(Int32(name, causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed,
                                         description=description))
            self._integer_ranges[name] = (minimum, maximum)
            return
        if kind in ("string", "file"):
            self.register_variable(String(name, causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed,
                                          description=description))
            if kind == "file":
                self._files.add(name)
            return
        if unit not in BASE_UNITS:
            raise ValueError("unit %r of %s is not in wec_common.BASE_UNITS" % (unit, name))
        if unit not in self._units:
            self._units.add(unit)
            self.register_units([Unit(unit, **BASE_UNITS[unit])])
        causality = {"parameter": Fmi3Causality.parameter, "input": Fmi3Causality.input,
                     "output": Fmi3Causality.output, "time": Fmi3Causality.independent}[kind]
        variability = Fmi3Variability.fixed if kind == "parameter" else Fmi3Variability.continuous
        extra = {}
        if kind == "output":
            extra["initial"] = Fmi3Initial.calculated if calculated else Fmi3Initial.exact
        self.register_variable(Float64(name, causality=causality, variability=variability, description=description,
                                       unit=unit, **extra))

    def step_refused(self, message):
        """What do_step returns when it cannot step: fmi3Error, with the reason in the log."""
        self.log(message, self.ERROR)
        return Fmi3StepResult(status=Fmi3Status.error)

    def set_float64(self, vrs, values):
        self._host_sets([self.vars[vr].name for vr in vrs if vr in self.vars])
        super().set_float64(vrs, values)
        if self.initialized:
            self.inputs_pending = True

    def get_float64(self, vrs):
        if self.inputs_pending:
            self._follow_inputs()
        return super().get_float64(vrs)

    def set_boolean(self, vrs, values):
        self._host_sets([self.vars[vr].name for vr in vrs if vr in self.vars])
        super().set_boolean(vrs, values)

    def set_int32(self, vrs, values):
        self._host_sets([self.vars[vr].name for vr in vrs if vr in self.vars])
        super().set_int32(vrs, values)

    def set_string(self, vrs, values):
        self._host_sets([self.vars[vr].name for vr in vrs if vr in self.vars])
        super().set_string(vrs, values)

    def to_xml(self, model_options=None):
        root = super().to_xml({} if model_options is None else model_options)
        vr = {v.name: v.value_reference for v in self.vars.values()}
        for node in root.find("ModelStructure").findall("Output"):
            name = next(n for n, r in vr.items() if str(r) == node.get("valueReference"))
            node.set("dependencies", " ".join(str(vr[d]) for d in self.dependencies.get(name, ())))
        ranges = {name: (lo, hi) for name, _, lo, _, hi in self._ranges}
        for node in root.find("ModelVariables"):
            if node.tag == "Float64" and node.get("name") in ranges:   # pythonfmu3 writes no min and max
                for key, value in zip(("min", "max"), ranges[node.get("name")]):
                    if value is not None:
                        node.set(key, "%.16g" % value)
            if node.get("name") in self._integer_ranges:
                for key, value in zip(("min", "max"), self._integer_ranges[node.get("name")]):
                    if value is not None:
                        node.set(key, str(int(value)))
            if node.get("name") in self._files:
                node.set("declaredType", "File")
        if self._files:
            types = Element("TypeDefinitions")
            SubElement(types, "StringType", {"name": "File", "description": "A file path"})
            after = [root.find(tag) for tag in ("UnitDefinitions", "CoSimulation")]
            root.insert(list(root).index(next(n for n in after if n is not None)) + 1, types)
        elements = self.annotation_elements()   # once: a chain's linearizes its dynamics
        if elements:
            annotation = SubElement(
                SubElement(SubElement(root, "Annotations"), "Annotation", {"type": self.ANNOTATION}),
                self.ANNOTATION_WRAPPER,
            )
            for tag, attributes in elements:
                SubElement(annotation, tag, attributes)
        return root

    def __init_time_tracking(self):
        """Keep the independent variable `time` at the end of the last step."""
        step = self.do_step

        def do_step(current_time, step_size):
            self.time = current_time + step_size
            return step(current_time, step_size)
        self.do_step = do_step  # type: ignore[method-assign]
