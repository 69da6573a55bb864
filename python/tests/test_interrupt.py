"""Long calls release the GIL and stop on Ctrl-C with KeyboardInterrupt; an exception
raised in a progress callback stops the run and propagates; nothing half-written."""

import os
import signal
import threading
import time

import pytest

import granlat
from conftest import TINY_DEM


@pytest.fixture(autouse=True)
def python_handles_sigint():
    """Python's own SIGINT handler (KeyboardInterrupt), whatever the process inherited: a
    shell starts background jobs with SIGINT ignored, and Python then keeps it ignored."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)

# A 34 x 34 anharmonic lattice in a bath, integrated with a fixed step (not the modal
# tier): about a minute of work unless stopped, a sample every few milliseconds.
LONG = """name = "long"
[lattice]
size = 34
boundary = "periodic"
[coupling]
f_bz_hz = 2.0
next_nearest_ratio = 0.1
quartic = 0.5
[damping]
rate = 0.3
[bath]
temperature = 1e-4
seed = 5
[initial]
thermal = true
[run]
duration = 4000.0
sample_hz = 2.0
integrator = "verlet"
step = 0.01
"""


def test_ctrl_c_stops_a_simulation_with_keyboard_interrupt():
    scene = granlat.Scene.from_toml(LONG)
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        granlat.simulate(scene)
    took = time.monotonic() - start
    timer.cancel()
    assert took < 10.0, f"stopped {took:.1f} s after the call began (Ctrl-C at 1 s)"


def test_the_gil_is_released_while_a_job_runs():
    scene = granlat.Scene.from_toml(LONG.replace("4000.0", "200.0"))
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    th = threading.Thread(target=tick)
    th.start()
    start = time.monotonic()
    granlat.simulate(scene)
    took = time.monotonic() - start
    stop.set()
    th.join()
    during = [t for t in ticks if start < t < start + took]
    # A thread that sleeps 10 ms a tick ticks ~100 times a second when it can run.
    assert took > 0.3 and len(during) > 0.3 * took / 0.01, (took, len(during))


def test_a_raising_progress_callback_stops_the_run():
    scene = granlat.Scene.from_toml(LONG)
    calls = []

    def progress(label, k, n):
        calls.append(k)
        if len(calls) == 3:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        granlat.simulate(scene, progress=progress)
    assert len(calls) == 3




def test_ctrl_c_stops_a_dem_run_leaving_no_finished_outputs(tmp_path):
    scene = tmp_path / "tiny.toml"
    # 400 periods of an 8 d box: minutes of work unless stopped.
    scene.write_text(TINY_DEM.replace("box = 5.0", "box = 8.0").replace("periods = 2", "periods = 400"))
    out = tmp_path / "run"
    timer = threading.Timer(1.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        granlat.dem_run(scene, out)
    timer.cancel()
    # Stopped: no summary of a finished run, no temporary left behind.
    assert not (out / "summary.json").exists()
    assert not [p for p in out.rglob(".*tmp*")]
