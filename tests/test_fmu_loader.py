"""Two faults of pythonfmu's binaries that a host of our FMUs would otherwise meet, and what makes up for them."""
import shutil
import subprocess
import sys

import pytest
from conftest import REPO


@pytest.mark.parametrize("name, module", [("Buoy1DoF", "buoy1dof"), ("SineWave", "sine_wave")])
def test_slave_namespace_survives_many_instantiations(fmus, name, module):
    """pythonfmu 0.7's loader drops a reference to the slave module's namespace at every instantiation
    (wec_fmi.balance_loader_reference gives it back): the namespace keeps its contents and its count,
    and the process ends cleanly (an unbalanced count frees it and corrupts the heap)."""
    code = """
import gc, sys
from fmpy import simulate_fmu
from orchestrator.cosim import fmi   # releases pythonfmu's interpreter guards before exit (see below)
counts = []
for i in range(30):
    simulate_fmu(%r, stop_time=0.02, step_size=0.01)
    gc.collect()
    namespace = vars(sys.modules[%r])
    assert %r in namespace, sorted(namespace)
    counts.append(sys.getrefcount(namespace))
print(counts[0], counts[-1])
""" % (str(fmus / ("%s.fmu" % name)), module, name)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=REPO)
    assert out.returncode == 0, out.stderr[-2000:]
    first, last = map(int, out.stdout.split())
    if name == "Buoy1DoF":   # a script without functions: nothing else holds its namespace
        assert first == last
    else:                    # pythonfmu leaks the classes its loader executes again, each holding the namespace
        assert last >= first


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="needs valgrind")
@pytest.mark.validate  # (make validate: valgrind)
@pytest.mark.parametrize("host", ["fmpy alone", "fmpy and orchestrator.cosim.fmi"])
def test_no_release_of_freed_memory_at_exit(fmus, host):
    """pythonfmu's binaries reset a static shared_ptr in their ELF destructor after C++ has destroyed it
    at exit (a corrupted heap now and then: exit code 134, seen in a Python with fmpy alone). The FMU's
    guard resets it first, from an exit handler it registers at the first instantiation (any host), and
    orchestrator.cosim.fmi at the interpreter's exit: valgrind sees no access to freed memory from
    finalizePythonInterpreter, with or without the orchestrator in the process."""
    code = ("from fmpy import simulate_fmu; %s"
            "simulate_fmu(%r, stop_time=0.01, step_size=0.01)"
            % ("from orchestrator.cosim import fmi; " if "orchestrator" in host else "", str(fmus / "Buoy1DoF.fmu")))
    out = subprocess.run(["valgrind", "--error-limit=no", "-q", sys.executable, "-c", code], capture_output=True,
                         text=True, timeout=600, cwd=REPO)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "finalizePythonInterpreter" not in out.stderr, out.stderr[-3000:]
