"""FMI 2.0 and 3.0 co-simulation calls on one FMU instance (fmpy underneath), with its log kept."""
import shutil
from ctypes import c_double, c_int, c_uint

from fmpy import extract
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, defaultCallbacks

STATUS = {0: "ok", 1: "warning", 2: "discard", 3: "error", 4: "fatal", 5: "pending"}


class FmuFailure(Exception):
    """An FMI call returned error or fatal; carries the call and the FMU's log."""

    def __init__(self, instance, call, status, messages):
        self.instance, self.call, self.status, self.messages = instance, call, status, messages
        log = " | ".join(m for m in messages if m) or "(the FMU logged nothing)"
        super().__init__("%s failed in %s (status %s); FMU log: %s" % (instance, call, STATUS.get(status, status), log))


class Instance:
    """One instantiated FMU: start values, initialization, stepping and array-based I/O."""

    def __init__(self, component, start_time, stop_time):
        self.name = component.name
        self.component = component
        self.messages = []
        md = component.model_description
        self.unzip_dir = extract(str(component.fmu))
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=component.name)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = defaultCallbacks.freeMemory
        self._alive = False
        self._call("fmi2Instantiate", self.fmu.instantiate, callbacks=self._callbacks, loggingOn=True)
        self._alive = True
        self._call("fmi2SetupExperiment", self.fmu.setupExperiment, startTime=start_time, stopTime=stop_time)

    def _log(self, env, instance, status, category, message):
        text = message.decode("utf-8", "replace") if message else ""
        self.messages.append("[%s] %s" % (STATUS.get(status, status), text))

    @property
    def alive(self):
        """False once freed, or after fmi2Fatal."""
        return self._alive

    def warnings(self):
        """Warnings and errors the FMU has logged so far."""
        return [m for m in self.messages if not m.startswith("[ok]")]

    def failure_log(self, status):
        """The log to show for a failed call; marks the instance dead after fmi2Fatal.

        After fmi2Fatal the instance is unusable. pythonfmu 0.7 has already released its Python
        objects then and would free them again in fmi2FreeInstance (a crash), so it is not freed.
        """
        if status >= 4:
            self._alive = False
        return self.warnings() or self.messages

    def _call(self, name, function, *args, **kwargs):
        try:
            return function(*args, **kwargs)
        except FMICallException as exc:
            raise FmuFailure(self.name, name, exc.status, self.failure_log(exc.status)) from None
        except Exception as exc:
            raise FmuFailure(self.name, name, 3, self.warnings() + [str(exc)]) from None

    def set_start_values(self, values):
        """Set parameters and inputs by name (before initialization)."""
        for name, value in values.items():
            var = self.component.variables[name]
            if var.type == "Real":
                self._call("fmi2SetReal", self.fmu.setReal, [var.vr], [float(value)])
            elif var.type == "Integer":
                self._call("fmi2SetInteger", self.fmu.setInteger, [var.vr], [int(value)])
            elif var.type == "Boolean":
                self._call("fmi2SetBoolean", self.fmu.setBoolean, [var.vr], [bool(value)])

    def enter_initialization(self):
        self._call("fmi2EnterInitializationMode", self.fmu.enterInitializationMode)

    def exit_initialization(self):
        self._call("fmi2ExitInitializationMode", self.fmu.exitInitializationMode)

    def real_buffers(self, names):
        """(value references, values) ctypes arrays for a fixed list of Real variables."""
        vrs = (c_uint * len(names))(*[self.component.variables[n].vr for n in names])
        return vrs, (c_double * len(names))()

    def integer_buffers(self, names):
        vrs = (c_uint * len(names))(*[self.component.variables[n].vr for n in names])
        return vrs, (c_int * len(names))()

    def _state_functions(self):
        """(FMI name, fmpy function) of the FMU-state calls: get, serialize, deserialize, set, free."""
        f = self.fmu
        return (("fmi2GetFMUstate", f.getFMUstate), ("fmi2SerializeFMUstate", f.serializeFMUstate),
                ("fmi2DeSerializeFMUstate", f.deSerializeFMUstate), ("fmi2SetFMUstate", f.setFMUstate),
                ("fmi2FreeFMUstate", f.freeFMUstate))

    def get_state(self):
        """The FMU's serialized state."""
        get, serialize, _, _, free = self._state_functions()
        state = self._call(*get)
        try:
            return bytes(self._call(*serialize, state))
        finally:
            self._call(*free, state)

    def set_state(self, blob):
        """Restore a serialized state; FmuFailure if the FMU refuses it (it then keeps its state)."""
        _, _, deserialize, set_, free = self._state_functions()
        before = len(self.messages)
        state = self._call(*deserialize, blob)
        try:
            self._call(*set_, state)
        finally:
            self._call(*free, state)
        refused = [m for m in self.messages[before:] if "state refused" in m]
        if refused:
            raise FmuFailure(self.name, set_[0], 3, refused)

    def raw_functions(self):
        """(fmi2SetReal, fmi2DoStep, fmi2GetReal) as bare ctypes functions that return the status.

        fmpy's wrappers cost a few microseconds per call; the master's step loop calls these
        directly and checks the status itself.
        """
        dll = self.fmu.dll
        return dll.fmi2SetReal, dll.fmi2DoStep, dll.fmi2GetReal

    def set_reals(self, vrs, values):
        self._call("fmi2SetReal", self.fmu.fmi2SetReal, self.fmu.component, vrs, len(vrs), values)

    def get_reals(self, vrs, values):
        self._call("fmi2GetReal", self.fmu.fmi2GetReal, self.fmu.component, vrs, len(vrs), values)

    def get_integers(self, vrs, values):
        self._call("fmi2GetInteger", self.fmu.fmi2GetInteger, self.fmu.component, vrs, len(vrs), values)

    def do_step(self, t, h):
        self._call("fmi2DoStep", self.fmu.fmi2DoStep, self.fmu.component, t, h, 1)

    def close(self):
        """Terminate and free the instance (errors ignored), and delete its unpacked files."""
        if self._alive:
            for function in (self.fmu.terminate, self.fmu.freeInstance):
                try:
                    function()
                except Exception:
                    pass
            self._alive = False
        shutil.rmtree(self.unzip_dir, ignore_errors=True)


class Instance3(Instance):
    """The same operations on an FMI 3.0 co-simulation FMU."""

    def __init__(self, component, start_time, stop_time):
        from fmpy.fmi3 import FMU3Slave
        self.name = component.name
        self.component = component
        self.messages = []
        self._times = (start_time, stop_time)
        md = component.model_description
        self.unzip_dir = extract(str(component.fmu))
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=component.name)
        self._alive = False
        self._call("fmi3InstantiateCoSimulation", self.fmu.instantiate, loggingOn=True, logMessage=self._log3)
        self._alive = True
        from ctypes import byref
        from fmpy.fmi3 import fmi3Boolean, fmi3Float64
        self._flags = [fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64()]
        self._flag_refs = [byref(f) for f in self._flags]

    def _log3(self, env, status, category, message):
        self._log(env, None, status, category, message)

    def set_start_values(self, values):
        for name, value in values.items():
            var = self.component.variables[name]
            if var.type == "Real":
                self._call("fmi3SetFloat64", self.fmu.setFloat64, [var.vr], [float(value)])
            elif var.type == "Integer":
                self._call("fmi3SetInt32", self.fmu.setInt32, [var.vr], [int(value)])
            elif var.type == "Boolean":
                self._call("fmi3SetBoolean", self.fmu.setBoolean, [var.vr], [bool(value)])

    def enter_initialization(self):
        self._call("fmi3EnterInitializationMode", self.fmu.enterInitializationMode,
                   startTime=self._times[0], stopTime=self._times[1])

    def exit_initialization(self):
        self._call("fmi3ExitInitializationMode", self.fmu.exitInitializationMode)

    def set_reals(self, vrs, values):
        self._call("fmi3SetFloat64", self.fmu.fmi3SetFloat64, self.fmu.component, vrs, len(vrs), values, len(values))

    def get_reals(self, vrs, values):
        self._call("fmi3GetFloat64", self.fmu.fmi3GetFloat64, self.fmu.component, vrs, len(vrs), values, len(values))

    def get_integers(self, vrs, values):
        self._call("fmi3GetInt32", self.fmu.fmi3GetInt32, self.fmu.component, vrs, len(vrs), values, len(values))

    def do_step(self, t, h):
        self._call("fmi3DoStep", self.fmu.fmi3DoStep, self.fmu.component, t, h, True, *self._flag_refs)

    def raw_functions(self):
        """FMI 3.0's calls behind the FMI 2.0 signatures the step loop uses."""
        dll, refs = self.fmu.dll, self._flag_refs
        set_f, step, get_f = dll.fmi3SetFloat64, dll.fmi3DoStep, dll.fmi3GetFloat64
        return (lambda c, vrs, n, values: set_f(c, vrs, n, values, n),
                lambda c, t, h, flag: step(c, t, h, flag, *refs),
                lambda c, vrs, n, values: get_f(c, vrs, n, values, n))

    def _state_functions(self):
        f = self.fmu
        return (("fmi3GetFMUState", f.getFMUState), ("fmi3SerializeFMUState", f.serializeFMUState),
                ("fmi3DeserializeFMUState", f.deserializeFMUState), ("fmi3SetFMUState", f.setFMUState),
                ("fmi3FreeFMUState", f.freeFMUState))


def open_instance(component, start_time, stop_time):
    """An Instance for the FMU's FMI version (2.0 or 3.0)."""
    if str(component.model_description.fmiVersion).startswith("3"):
        return Instance3(component, start_time, stop_time)
    return Instance(component, start_time, stop_time)
