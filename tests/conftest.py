"""Suite-wide set-up.

SIGINT: a process started in the background by a non-interactive shell (``cmd &`` in a CI
script) inherits SIGINT ignored, and Python then installs no KeyboardInterrupt handler. The
Ctrl-C tests (tests/test_cosim_interrupt.py, the sweep's Ctrl-C test, whose child processes
inherit the disposition) need the normal one, so it is restored here for the test process and
therefore for everything it starts.

Two test processes run side by side (``-n 2 --dist loadfile`` in pyproject.toml: most of the
suite is child processes, FMU builds and small runs that use one core), each with one numba
thread: on two busy cores numba's parallel loops are many times slower than one thread. The tests
of thread-count independence set the counts they compare themselves.
"""
import os
import signal

signal.signal(signal.SIGINT, signal.default_int_handler)

if os.environ.get("PYTEST_XDIST_WORKER"):
    import numba

    numba.set_num_threads(1)
