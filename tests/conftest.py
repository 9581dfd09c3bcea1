"""Suite-wide set-up.

SIGINT: a process started in the background by a non-interactive shell (``cmd &`` in a CI
script) inherits SIGINT ignored, and Python then installs no KeyboardInterrupt handler. The
Ctrl-C tests (tests/test_cosim_interrupt.py, the sweep's Ctrl-C test, whose child processes
inherit the disposition) need the normal one, so it is restored here for the test process and
therefore for everything it starts.

Two test processes run side by side (``-n 2 --dist loadfile`` in pyproject.toml: most of the
suite is child processes, FMU builds and small runs that use one core), each with one numba
thread: on two busy cores numba's parallel loops are many times slower than one thread. The tests
of thread-count independence set the counts they compare themselves. Before the two start, the
controlling process fills numba's cache (``python -m fluid_isph.warmup``), so that they do not
each compile the whole solver.
"""
import os
import signal
import subprocess
import sys
from pathlib import Path

signal.signal(signal.SIGINT, signal.default_int_handler)

if os.environ.get("PYTEST_XDIST_WORKER"):
    import numba

    numba.set_num_threads(1)


def pytest_configure(config):
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    proc = subprocess.run([sys.executable, "-m", "fluid_isph.warmup"], cwd=Path(__file__).resolve().parents[1],
                          capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:  # the tests then compile for themselves, and show what is broken
        print(f"numba warm-up failed (exit code {proc.returncode}):\n{proc.stderr[-2000:]}", file=sys.stderr)


# the longest files first, so that neither test process is left alone with one of them at the end
LONGEST_FIRST = ("test_sweep.py", "test_standing_wave.py", "test_cosim_implicit.py", "test_cosim_run.py")


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(LONGEST_FIRST)))  # stable: the rest keeps its order
