"""An SD-DEM encounter still running at the session's wall-time limit is suspended into the
checkpoint and continued by the next session: a run cut into many short sessions equals the
uninterrupted run (all columns but the timings), and the suspended work is reported."""

import polars as pl
from heteroagg import Simulation, SimulationConfig
from heteroagg.simulation import read_checkpoint, without_timings

CFG = SimulationConfig(x_a=0.5, n_particles=6, seed=3, strain_end=1e6, max_encounters=3,
                       encounter_model="sd-dem", sample_every=1, snapshot_every=1000,
                       surface_orientations=4, surface_darts=200)


def test_wall_time_limit_inside_encounters_resumes_exactly(tmp_path):
    whole = Simulation(CFG).run()
    assert (whole.events["steps"] > 100).all()  # long enough to be cut many times
    # 0.5 ms sessions: a few DEM steps each, far shorter than one encounter (100-500 steps,
    # 2-20 ms), so nearly every session stops inside one.
    cfg = CFG.replace(wall_time_limit=0.0005)
    ck = tmp_path / "cut.hamc"
    sessions, suspended, pending = 0, 0, []
    while True:
        sessions += 1
        assert sessions < 2000, "no progress between sessions"
        r = Simulation(cfg).run(checkpoint=ck, resume=True)
        if r.complete:
            break
        assert r.stop_reason == "wall_time_limit"
        _, p = read_checkpoint(ck)
        if p["pending_cpu_time"] > 0.0:
            suspended += 1
            pending.append((p["encounters"], p["pending_cpu_time"]))
    assert suspended >= 3, f"{suspended} of {sessions} sessions stopped inside an encounter"
    for name in ("timeseries", "events", "clusters", "particles"):
        assert without_timings(getattr(r, name)).equals(
            without_timings(getattr(whole, name))), name
    # The CPU time held by a suspended encounter grows while it runs and ends up in its row.
    by_encounter = {}
    for k, cpu in pending:
        assert cpu >= by_encounter.get(k, 0.0)
        by_encounter[k] = cpu
    cpu = r.events.select(pl.col("cpu_time")).to_series()
    for k, held in by_encounter.items():
        assert cpu[k] >= held
