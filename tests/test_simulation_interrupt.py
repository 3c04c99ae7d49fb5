"""Ctrl-C (a real SIGINT) during long engine calls.

The engine runs on a worker thread while the calling thread polls for signals every 50 ms; a
KeyboardInterrupt stops the Rust work within one DEM step. Checks:
1. a single SD-DEM encounter (20 + 1 spheres) stops long before it would have finished: the
   interrupted call takes less than half the wall time of the same encounter run to its end,
   measured in the same test, so the bound does not depend on the machine's speed;
2. a Monte Carlo SD-DEM run interrupted mid-run writes a checkpoint, and resuming it gives
   exactly the uninterrupted run (the encounter in progress is discarded and re-run);
3. parallel realizations (``run_realizations``, a rayon pool) stop on Ctrl-C as well.
"""

import os
import signal
import threading
import time

import heteroagg as ha
import numpy as np
import pytest
from _clusters import random_cluster
from heteroagg import Simulation, SimulationConfig
from heteroagg.simulation import without_timings


@pytest.fixture(autouse=True)
def keyboard_interrupt_on_sigint():
    """Python installs its KeyboardInterrupt handler only when SIGINT is not ignored at start-up
    (a shell starts background jobs with SIGINT ignored); install it for these tests."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def sigint_after(seconds):
    timer = threading.Timer(seconds, os.kill, args=(os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def cluster_and_monomer(n=20):
    a = ha.PhysicalParams().radius
    pos, _ = random_cluster(n, seed=4)
    pos -= pos.mean(axis=0)
    r = np.max(np.linalg.norm(pos, axis=1)) + 1.0
    pj = np.array([[0.4, 1.0, -(5.0 * r + 1.0)]])
    return pos * a, pj * a, ["A"] * n, ["B"]


def test_ctrl_c_stops_a_long_encounter_promptly():
    args = cluster_and_monomer()
    t0 = time.perf_counter()
    full = ha.simulate_encounter(*args)
    t_full = time.perf_counter() - t0
    assert full.outcome == "aggregated" and full.steps > 1000
    timer = sigint_after(0.1 * t_full)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        ha.simulate_encounter(*args)
    t_int = time.perf_counter() - t0
    timer.join()
    assert t_int < 0.5 * t_full, (t_int, t_full)
    # the engine is usable again and gives the same encounter
    again = ha.simulate_encounter(*args)
    assert again.steps == full.steps and np.array_equal(again.positions_j, full.positions_j)


CFG = SimulationConfig(x_a=0.5, n_particles=40, seed=3, strain_end=3000.0,
                       encounter_model="sd-dem", sample_every=5)


def test_ctrl_c_in_an_sd_dem_run_checkpoints_and_resumes_exactly(tmp_path):
    t0 = time.perf_counter()
    full = Simulation(CFG).run()
    t_full = time.perf_counter() - t0
    ck = tmp_path / "run.ckpt"
    timer = sigint_after(0.4 * t_full)
    with pytest.raises(KeyboardInterrupt):
        Simulation(CFG).run(checkpoint=ck)
    timer.join()
    assert ck.exists()
    resumed = Simulation.resume(ck)
    for name in ("timeseries", "events"):
        a, b = getattr(resumed, name), getattr(full, name)
        assert without_timings(a).equals(without_timings(b)), name


def test_ctrl_c_stops_parallel_realizations():
    # Uninterrupted, these four runs take ≈ 140 s on 2 cores (one takes 69 s here); a missed
    # interrupt would raise only after they end, so the 5 s bound tells the two apart.
    timer = sigint_after(0.3)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        ha.run_realizations(CFG.replace(strain_end=2e4), [1, 2, 3, 4], threads=2)
    t_int = time.perf_counter() - t0
    timer.join()
    assert t_int < 5.0, t_int
