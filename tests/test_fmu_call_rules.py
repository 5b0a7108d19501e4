"""The FMI calls a host may get wrong, through fmpy's raw API, in all four of our FMU kinds (Python and C, FMI 2.0 and
3.0): a state freed twice or never handed out, bytes that are not a state of this FMU, a doStep that does not start
where the last one ended. Each is refused with an error status and a log line, and the instance goes on; a state
set or deserialized continues bit for bit, from its own time. (pythonfmu's own layer crashes on the first and takes
the others: our Python FMUs' binary is the guard of blocks/c/guard in front of it.)"""
import ctypes

import numpy as np
import pytest
from fmu_driver import Driver

H = 0.1
KINDS = ["fmus", "fmus3", "cfmus", "cfmus3"]


def _states(d):
    """The FMU's (get, set, free, serialize, deserialize) state functions in fmpy's names for its FMI version."""
    f = d.fmu
    if d.fmi3:
        return f.getFMUState, f.setFMUState, f.freeFMUState, f.serializeFMUState, f.deserializeFMUState
    return f.getFMUstate, f.setFMUstate, f.freeFMUstate, f.serializeFMUstate, f.deSerializeFMUstate


def _run(d, first, n):
    rows = []
    for k in range(first, first + n):
        d.set(d.input_values(k * H))
        d.step(k * H, H)
        rows.append(d.get())
    return np.array(rows)


@pytest.fixture(params=KINDS)
def folder(request):
    return request.getfixturevalue(request.param)


def test_states_and_steps_a_host_gets_wrong_are_refused_and_the_instance_goes_on(folder, capfd):
    from fmpy.fmi1 import FMICallException
    d = Driver(folder / "LinearPTO.fmu")
    other = Driver(folder / "LinearGenerator.fmu", instance="other")
    get, set_, free, serialize, deserialize = _states(d)
    try:
        _run(d, 0, 3)
        state = get()
        blob = serialize(state)
        reference = _run(d, 3, 5)
        set_(state)   # back to t = 0.3 s: the steps go on from the state's time
        assert np.array_equal(_run(d, 3, 5), reference)
        set_(deserialize(blob))   # a deserialized state carries its time too
        assert np.array_equal(_run(d, 3, 5), reference)

        capfd.readouterr()
        altered = bytearray(blob)
        altered[-3] ^= 0x20
        foreign = _states(other)[3](_states(other)[0]())
        for bad, reason in ((b"garbage bytes", "refused"), (bytes(altered), "refused"),
                            (foreign, "refused")):
            with pytest.raises(FMICallException):
                deserialize(bad)
            assert reason in capfd.readouterr().out
        stale = ctypes.c_void_p(state.value)   # the pointer as a host that kept a copy holds it
        free(state)
        for call in (free, set_):
            with pytest.raises(FMICallException):
                call(stale)
            assert "live" in capfd.readouterr().out

        with pytest.raises(FMICallException):
            d.step(5.0, H)   # the last step ended at 0.8 s
        assert "where the last step ended at t = 0.8" in capfd.readouterr().out
        set_(deserialize(blob))
        assert np.array_equal(_run(d, 3, 5), reference)   # the instance is whole after every refusal
    finally:
        d.close()
        other.close()
