"""FMI 2.0 and 3.0 co-simulation calls on one FMU instance (fmpy underneath), with its log kept."""

import atexit
import ctypes
import functools
import os
import shutil
from ctypes import byref, c_double, c_int, c_uint
from typing import Any

from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2FMUstate

from ..archives import extract

STATUS = {0: "ok", 1: "warning", 2: "discard", 3: "error", 4: "fatal", 5: "pending"}


def release_pythonfmu_state(dll):
    """Destroy the interpreter guard of a pythonfmu (or pythonfmu3) binary now, not at process exit.

    Those binaries keep a static std::shared_ptr (their PyState) that C++ destroys among the exit
    handlers, and then reset it once more from their ELF destructor (finalizePythonInterpreter,
    run later by _dl_fini): a release of freed memory, which corrupts the heap at exit now and then
    ("corrupted double-linked list", exit code 134). The libraries stay loaded after dlclose (their
    unique C++ symbols make them NODELETE), so every one that ran an instance does it. Resetting
    the pointer here first leaves nothing for the second release. In a Python host the guard holds
    nothing (the interpreter is the host's), so this is safe at any time.
    """
    finalize = getattr(dll, "finalizePythonInterpreter", None)
    if finalize is not None:
        finalize.restype = None
        finalize()


def release_all_pythonfmu_states():
    """release_pythonfmu_state for every FMU binary mapped in this process (at exit, for the binaries
    that other code, fmpy.simulate_fmu for one, loaded and let go)."""
    try:
        with open("/proc/self/maps") as maps:
            paths = {
                line.split(None, 5)[5].strip().replace(" (deleted)", "")
                for line in maps
                if len(line.split(None, 5)) == 6 and "/binaries/" in line and ".so" in line
            }
    except OSError:
        return
    for path in paths:
        try:
            dll = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_NOW)
        except OSError:
            continue
        release_pythonfmu_state(dll)


atexit.register(release_all_pythonfmu_states)


#: the start of the line pythonfmu logs after a slave's exception (the slave's own message says what went wrong)
PYTHONFMU_TRAILER = "Fatal py exception encountered"


class FmuFailure(Exception):
    """An FMI call returned error or fatal; carries the call and the FMU's log."""

    def __init__(self, instance, call, status, messages):
        self.instance, self.call, self.status, self.messages = instance, call, status, messages
        lines = [" ".join(m.split()) for m in messages if m and m.strip()]
        # pythonfmu adds a line of its own after the slave's message: 'Fatal py exception encountered: [call] ...'
        told = [m for m in lines if PYTHONFMU_TRAILER not in m]
        log = " | ".join(told or lines) or "(the FMU logged nothing)"
        super().__init__("%s failed in %s (status %s); FMU log: %s" % (instance, call, STATUS.get(status, status), log))


class Instance:
    """One instantiated FMU: start values, initialization, stepping and array-based I/O."""

    #: The FMI functions behind raw_functions(), as their FMI version names them (for messages).
    RAW_NAMES = ("fmi2SetReal", "fmi2DoStep", "fmi2GetReal")
    #: fmpy's class for the FMU's interface
    FMU_CLASS = FMU2Slave

    @staticmethod
    def interface(md):
        """The model description's part for the interface this class runs."""
        return md.coSimulation

    def __init__(self, component, start_time, stop_time):
        self.name = component.name
        self.component = component
        self.messages = []
        md = component.model_description
        self.unzip_dir = extract(str(component.fmu))
        self.fmu = self.FMU_CLASS(
            guid=md.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.interface(md).modelIdentifier,
            instanceName=component.name,
        )
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = defaultCallbacks.freeMemory
        self._alive = False
        try:
            self._call("fmi2Instantiate", self.fmu.instantiate, callbacks=self._callbacks, loggingOn=True)
            self._alive = True
            self._call("fmi2SetupExperiment", self.fmu.setupExperiment, startTime=start_time, stopTime=stop_time)
        except BaseException:
            self.close()
            raise

    def _log(self, env, instance, status, category, message):
        """An FMI 2.0 log message: its text is a printf format whose arguments ctypes cannot read; ours (the C
        FMUs) and most FMUs pass the text itself, '%' doubled."""
        text = message.decode("utf-8", "replace").replace("%%", "%") if message else ""
        self.messages.append("[%s] %s" % (STATUS.get(status, status), text))

    @property
    def alive(self):
        """False once freed, or after fmi2Fatal."""
        return self._alive

    #: FMI 3.0's terminateSimulation flag of the last doStep (a ctypes boolean), None for FMI 2.0
    terminate_flag = None

    def completed_to(self, t):
        """After fmi2Discard: whether the FMU reached t all the same (fmi2LastSuccessfulTime >= t)."""
        from fmpy.fmi2 import fmi2LastSuccessfulTime

        try:
            last = self.fmu.getRealStatus(fmi2LastSuccessfulTime)
        except Exception:  # an FMU that does not tell
            return False
        return last >= t - 1e-9 * max(1.0, abs(t))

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

    #: FMI 2.0: the fmpy method behind each FMI type (an Enumeration is an Integer)
    ACCESSORS = {
        "Real": "Real",
        "Integer": "Integer",
        "Enumeration": "Integer",
        "Boolean": "Boolean",
        "String": "String",
    }
    PREFIX = "fmi2"

    def _accessor(self, fmi_type):
        name = self.ACCESSORS.get(fmi_type)
        if name is None:
            raise FmuFailure(
                self.name, "%sGet/Set" % self.PREFIX, 3, ["this master cannot read or write a %s variable" % fmi_type]
            )
        return name

    def get_values(self, fmi_type, vrs, n_values):
        """The values of variables of one FMI type (n_values in all: arrays count their elements)."""
        name = self._accessor(fmi_type)
        values = self._call("%sGet%s" % (self.PREFIX, name), getattr(self.fmu, "get" + name), list(vrs))
        if fmi_type == "Boolean":
            return [bool(v) for v in values]
        if fmi_type == "String":
            return [v.decode("utf-8", "replace") if isinstance(v, bytes) else (v or "") for v in values]
        return list(values)

    def set_values(self, fmi_type, vrs, values):
        name = self._accessor(fmi_type)
        self._call("%sSet%s" % (self.PREFIX, name), getattr(self.fmu, "set" + name), list(vrs), list(values))

    def set_start_values(self, values):
        """Set parameters and inputs by name (before initialization); an array takes the list of its values."""
        for name, value in values.items():
            var = self.component.variables[name]
            self.set_values(var.fmi_type, [var.vr], value if var.shape else [value])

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
        return (
            ("fmi2GetFMUstate", f.getFMUstate),
            ("fmi2SerializeFMUstate", f.serializeFMUstate),
            ("fmi2DeSerializeFMUstate", f.deSerializeFMUstate),
            ("fmi2SetFMUstate", f.setFMUstate),
            ("fmi2FreeFMUstate", f.freeFMUstate),
        )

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

    def save_state(self):
        """The FMU's state in memory (fmi2GetFMUstate); give it back to free_state. Bare calls: the
        master saves states at every step when it may split steps at events."""
        state = self._state_type()
        status = self._raw_state[0](self.fmu.component, byref(state))
        if status > 1:
            raise FmuFailure(self.name, self._state_names[0], status, self.failure_log(status))
        return state

    def restore_state(self, state):
        """Put the FMU back to a state from save_state (fmi2SetFMUstate)."""
        status = self._raw_state[1](self.fmu.component, state)
        if status > 1:
            raise FmuFailure(self.name, self._state_names[1], status, self.failure_log(status))

    def free_state(self, state):
        if self._alive:
            status = self._raw_state[2](self.fmu.component, byref(state))
            if status > 1:
                raise FmuFailure(self.name, self._state_names[2], status, self.failure_log(status))

    @functools.cached_property
    def _raw_state(self):
        """(get, set, free) FMU state as bare ctypes functions, looked up once."""
        dll = self.fmu.dll
        return dll.fmi2GetFMUstate, dll.fmi2SetFMUstate, dll.fmi2FreeFMUstate

    _state_names = ("fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate")

    @staticmethod
    def _state_type():
        return fmi2FMUstate()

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
        release_pythonfmu_state(self.fmu.dll)  # the library stays loaded even after fmi2FreeInstance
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

    RAW_NAMES = ("fmi3SetFloat64", "fmi3DoStep", "fmi3GetFloat64")

    def __init__(self, component, start_time, stop_time):
        from fmpy.fmi3 import FMU3Slave

        self.name = component.name
        self.component = component
        self.messages = []
        self._times = (start_time, stop_time)
        md = component.model_description
        self.unzip_dir = extract(str(component.fmu))
        self.fmu = FMU3Slave(
            guid=md.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=component.name,
        )
        self._alive = False
        try:
            self._call("fmi3InstantiateCoSimulation", self.fmu.instantiate, loggingOn=True, logMessage=self._log3)
        except BaseException:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)
            raise
        self._alive = True
        from ctypes import byref

        from fmpy.fmi3 import fmi3Boolean, fmi3Float64

        self._flags = [fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64()]
        self._flag_refs = [byref(f) for f in self._flags]
        self.terminate_flag = self._flags[1]

    def _log3(self, env, status, category, message):
        self._log(env, None, status, category, message)

    ACCESSORS = {
        t: t
        for t in (
            "Float64",
            "Float32",
            "Int8",
            "UInt8",
            "Int16",
            "UInt16",
            "Int32",
            "UInt32",
            "Int64",
            "UInt64",
            "Boolean",
            "String",
            "Binary",
        )
    }
    ACCESSORS["Enumeration"] = "Int64"
    PREFIX = "fmi3"

    def get_values(self, fmi_type, vrs, n_values):
        name = self._accessor(fmi_type)
        values = self._call("fmi3Get%s" % name, getattr(self.fmu, "get" + name), list(vrs), n_values)
        return [bool(v) for v in values] if fmi_type == "Boolean" else list(values)

    def enter_initialization(self):
        self._call(
            "fmi3EnterInitializationMode",
            self.fmu.enterInitializationMode,
            startTime=self._times[0],
            stopTime=self._times[1],
        )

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
        return (
            lambda c, vrs, n, values: set_f(c, vrs, n, values, n),
            lambda c, t, h, flag: step(c, t, h, flag, *refs),
            lambda c, vrs, n, values: get_f(c, vrs, n, values, n),
        )

    @functools.cached_property
    def _raw_state(self):
        dll = self.fmu.dll
        return dll.fmi3GetFMUState, dll.fmi3SetFMUState, dll.fmi3FreeFMUState

    _state_names = ("fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState")

    @staticmethod
    def _state_type():
        from fmpy.fmi3 import fmi3FMUState

        return fmi3FMUState()

    def _state_functions(self):
        f = self.fmu
        return (
            ("fmi3GetFMUState", f.getFMUState),
            ("fmi3SerializeFMUState", f.serializeFMUState),
            ("fmi3DeserializeFMUState", f.deserializeFMUState),
            ("fmi3SetFMUState", f.setFMUState),
            ("fmi3FreeFMUState", f.freeFMUState),
        )


class Reader:
    """Reads a fixed list of variables of one instance (any type, array elements) with one call per FMI type;
    scalar Reals through the bare buffers."""

    def __init__(self, instance: Any, names: list[str]) -> None:
        self.instance, self.names = instance, list(names)
        variables = instance.component.variables
        self._groups: dict[str, list[Any]] = {}  # FMI type -> [value references, number of values, {vr: offset}]
        self._where = []  # per name: (FMI type, index in that type's values)
        for name in self.names:
            v = variables[name]
            whole = variables[v.parent] if v.parent else v
            group = self._groups.setdefault(v.fmi_type, [[], 0, {}])
            if whole.vr not in group[2]:
                group[2][whole.vr] = group[1]
                group[0].append(whole.vr)
                group[1] += whole.size
            self._where.append((v.fmi_type, group[2][whole.vr] + (v.element or 0)))
        self._buffers = {}
        for fmi_type, (vrs, n, _) in self._groups.items():
            if fmi_type in ("Real", "Float64") and n == len(vrs):
                buffers = (c_uint * len(vrs))(*vrs), (c_double * n)()
                self._buffers[fmi_type] = buffers
        self._get_real, self._component = instance.raw_functions()[2], instance.fmu.component
        # scalar Reals only, in the order of the names: one bare call gives the answer
        self._direct = (
            next(iter(self._buffers.values()))
            if len(self._groups) == len(self._buffers) == 1
            and [i for _, i in self._where] == list(range(len(self.names)))
            else None
        )

    def _reals(self, vr_array, buffer):
        status = self._get_real(self._component, vr_array, len(vr_array), buffer)
        if status > 1:
            inst = self.instance
            raise FmuFailure(inst.name, inst.RAW_NAMES[2], status, inst.failure_log(status))
        return list(buffer)

    def read(self):
        """The values, in the order of the names."""
        if self._direct is not None:
            return self._reals(*self._direct)
        values = {}
        for fmi_type, (vrs, n, _) in self._groups.items():
            if fmi_type in self._buffers:
                values[fmi_type] = self._reals(*self._buffers[fmi_type])
            else:
                values[fmi_type] = self.instance.get_values(fmi_type, vrs, n)
        return [values[t][i] for t, i in self._where]


class Writer:
    """Sets a fixed list of input variables of one instance (any type, array elements) with one call per FMI
    type. An array is set whole: its elements not in the list keep their last values (the start values first)."""

    def __init__(self, instance, names, start):
        from .types import from_text

        self.instance, self.names = instance, list(names)
        variables = instance.component.variables
        self._groups: dict[str, list[Any]] = {}  # FMI type -> [value references, values]
        self._where = []
        for name in self.names:
            v = variables[name]
            whole = variables[v.parent] if v.parent else v
            group = self._groups.setdefault(v.fmi_type, [[], [], {}])
            if whole.vr not in group[2]:
                group[2][whole.vr] = len(group[1])
                group[0].append(whole.vr)
                initial = start.get(whole.name)
                if initial is None:
                    text = str(whole.start) if whole.start is not None else ""
                    parts = text.split() if whole.shape else [text]
                    initial = []
                    for part in (parts or [""]) * (whole.size if len(parts) < 2 else 1):
                        try:
                            initial.append(from_text(part, whole.fmi_type, whole.items) if part else None)
                        except ValueError:
                            initial.append(None)
                    initial = [_zero(whole.fmi_type) if x is None else x for x in initial][: whole.size]
                elif not whole.shape:
                    initial = [initial]
                group[1].extend(initial)
            self._where.append((v.fmi_type, group[2][whole.vr] + (v.element or 0)))

    def current(self, name):
        t, i = self._where[self.names.index(name)]
        return self._groups[t][1][i]

    def write(self, values):
        for (t, i), value in zip(self._where, values):
            self._groups[t][1][i] = value
        for fmi_type, (vrs, current, _) in self._groups.items():
            self.instance.set_values(fmi_type, vrs, current)


def _zero(fmi_type):
    from .types import family

    return {"Real": 0.0, "Integer": 0, "Enumeration": 1, "Boolean": False, "String": "", "Binary": b""}.get(
        family(fmi_type), 0
    )
