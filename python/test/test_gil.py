"""The GIL is released during long calls: other Python threads run while
the library works, and two threads estimating at once take about the time
of one on two cores."""
import os
import signal
import threading
import time

import pytest

import roadprof as rp


@pytest.fixture(scope="module")
def long_run():
    # 9478 samples: 0.65 s of Kalman smoothing on a loaded core.
    road = rp.synthesize_road("D", length_m=950, seed=11)
    return rp.simulate(road, speed_m_per_s=20)


def test_python_runs_while_the_library_estimates(long_run):
    # Holding the GIL, the call would stop this thread's loop for its whole
    # length; released, the loop counts on. Independent of the machine's load.
    started, done = threading.Event(), threading.Event()

    def work():
        started.set()
        rp.estimate_kalman(long_run)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    time.sleep(0.01)  # let the worker enter the library
    count = 0
    while not done.is_set():
        count += 1
    t.join()
    assert count > 1000, f"only {count} loop iterations ran during the estimate"


def test_ctrl_c_during_a_call_interrupts_when_it_returns(long_run):
    # The library has no cancel hook: the call runs to its end, then the
    # interrupt is raised (a SIGINT 50 ms in, well inside the call).
    timer = threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        rp.estimate_kalman(long_run)
    timer.join()
    assert time.perf_counter() - t0 > 0.05
