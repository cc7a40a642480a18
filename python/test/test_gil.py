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


def test_two_threads_take_about_the_time_of_one(long_run):
    if (os.cpu_count() or 1) < 2:
        pytest.skip("needs two cores")
    load = os.getloadavg()[0]
    if load > 0.5 * (os.cpu_count() or 1):
        # The cores are busy with other work: two threads cannot both get
        # one, and the ratio measures the machine, not the GIL.
        pytest.skip(f"load average {load:.1f} on {os.cpu_count()} cores")

    def best_of(n, f):
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            f()
            times.append(time.perf_counter() - t0)
        return min(times)

    one = best_of(3, lambda: rp.estimate_kalman(long_run))

    def two():
        ts = [threading.Thread(target=rp.estimate_kalman, args=(long_run,)) for _ in range(2)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    both = best_of(3, two)
    # Held, the GIL would make it 2.0 or more. Measured 1.52 (best of 5) with
    # the load average at 18.7 on 2 cores, 2.0 with two other processes on
    # both cores (docs/python.md): the ratio needs free cores, hence the skip
    # above; 1.7 leaves room for a little other work.
    assert both < 1.7 * one, f"two threads {both:.3f} s, one {one:.3f} s"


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
