"""``SimulationConfig(stop_at_plateau=True)``: the run ends at the first time-series sample at
which ``analysis.plateau_reached`` reports a plateau, whatever the chunking, checkpoints and
resumes.

The runs are ballistic (fast and exact). Their ⟨P⟩ keeps growing, so the settings are chosen
such that a fluctuation of the growth rate passes the test: with a rate at or below 0.7 of its
peak over windows of 1000, held 250, seed 1 passes at its 98th sample (γ̇t ≈ 5.5·10³, found by
scanning the samples of the full run). This checks the stop itself; plateau_onset and
earliest_plateau, the two halves of plateau_reached, have their own tests
(test_analysis_growth.py).
"""

import heteroagg as ha
import pytest
from _resume import interrupt_after_first_chunk
from heteroagg.analysis import aggregation_budget, plateau_eta, plateau_onset, plateau_reached
from heteroagg.simulation import _PlateauStop, without_timings
from heteroagg.sweep import run_id

BASE = ha.SimulationConfig(x_a=0.5, n_particles=400, seed=1, strain_end=1e4,
                           encounter_model="ballistic", sample_every=5, snapshot_every=50,
                           surface_orientations=2, surface_darts=100)
STOP = BASE.replace(stop_at_plateau=True, plateau_fraction=0.7, plateau_window=1000.0,
                    plateau_hold=250.0)
ARGS = (0.7, 1000.0)


def same_run(a, b):
    assert a.timeseries.equals(b.timeseries)
    assert without_timings(a.events).equals(without_timings(b.events))
    assert a.clusters.equals(b.clusters) and a.particles.equals(b.particles)


@pytest.fixture(scope="module")
def full():
    return ha.Simulation(BASE).run()


@pytest.fixture(scope="module")
def stopped():
    return ha.Simulation(STOP).run()


def test_the_run_stops_at_the_first_sample_that_passes(full, stopped):
    ts = stopped.timeseries
    assert stopped.stop_reason == "plateau" and stopped.complete
    assert plateau_reached(ts, *ARGS, hold=250.0) is not None
    assert plateau_reached(ts.head(ts.height - 1), *ARGS, hold=250.0) is None
    assert ts["strain"][-1] < 0.6 * BASE.strain_end
    # up to the stop it is the run without the stop
    n = stopped.events.height
    assert ts["encounter"][-1] == n and n % BASE.sample_every == 0
    assert ts.equals(full.timeseries.head(ts.height))
    assert without_timings(stopped.events).equals(without_timings(full.events).head(n))
    # the full run passes the same test at the same sample first
    first = next(k for k in range(3, full.timeseries.height + 1)
                 if plateau_reached(full.timeseries.head(k), *ARGS, hold=250.0) is not None)
    assert first == ts.height


def test_growth_in_the_last_half_window_postpones_the_stop(full):
    # Rate ≤ 0.6 of the peak over windows of 500, held 250: plateau_onset alone passes at the
    # 96th sample, where aggregations in the last half window, outside every full window, are
    # bound to fail the test once the run goes on. plateau_reached waits for the 121st sample
    # (both found by scanning the full run), and so does the stop.
    args, hold = (0.6, 500.0), 250.0
    ts = full.timeseries
    onset_only = next(k for k in range(3, ts.height + 1)
                      if plateau_onset(ts.head(k), *args, hold=hold) is not None)
    reached = next(k for k in range(3, ts.height + 1)
                   if plateau_reached(ts.head(k), *args, hold=hold) is not None)
    assert (onset_only, reached) == (96, 121)
    # plateau_onset alone takes its pass back: it fails at every sample from the 97th to the
    # 120th
    assert all(plateau_onset(ts.head(k), *args, hold=hold) is None for k in range(97, 121))
    cfg = BASE.replace(stop_at_plateau=True, plateau_fraction=0.6, plateau_window=500.0,
                       plateau_hold=hold)
    stopped = ha.Simulation(cfg).run()
    assert stopped.stop_reason == "plateau" and stopped.timeseries.height == reached
    assert stopped.timeseries.equals(ts.head(reached))


def test_the_stop_does_not_depend_on_chunking(stopped):
    sim = ha.Simulation(STOP)
    sim.chunk_events, sim.chunk_seconds = 3, 1e-6
    same_run(sim.run(), stopped)


def test_resume_stops_at_the_same_sample(tmp_path, stopped):
    ck = tmp_path / "run.hamc"
    # the stop advances the engine one sample at a time: the first chunk ends at sample 1
    seen = interrupt_after_first_chunk(STOP, ck, 40)
    assert seen == [BASE.sample_every]
    resumed = ha.Simulation.resume(ck)
    assert resumed.stop_reason == "plateau"
    same_run(resumed, stopped)
    # a checkpoint at the plateau stops again at once; without the stop the run goes on
    again = ha.Simulation.resume(ck)
    assert again.stop_reason == "plateau"
    same_run(again, stopped)
    stored, progress = ha.read_checkpoint(ck)
    assert stored.stop_reason == "plateau" and stored.complete and progress["done"] is None
    on = ha.Simulation(BASE).run(checkpoint=ck, resume=True)
    assert on.stop_reason == "strain_end"
    same_run(on, ha.Simulation(BASE).run())


def test_plateau_settings_are_validated():
    for field, bad in (("plateau_fraction", 0.0), ("plateau_fraction", 1.0),
                       ("plateau_window", 0.0), ("plateau_window", float("inf")),
                       ("plateau_hold", -1.0), ("stop_at_plateau", 1)):
        with pytest.raises(ValueError, match=field):
            BASE.replace(**{field: bad})
    with pytest.raises(ValueError, match="stop_at_plateau"):
        ha.run_realizations(STOP, [1, 2])


def test_plateau_settings_enter_the_run_identity_only_when_on():
    assert run_id(BASE) == run_id(BASE.replace(plateau_window=5.0, plateau_hold=0.0))
    assert run_id(STOP) != run_id(BASE)
    assert run_id(STOP) != run_id(STOP.replace(plateau_hold=600.0))
    # the stored configuration round-trips (it is in the checkpoint and Parquet metadata)
    assert ha.SimulationConfig.from_dict(STOP.to_dict()) == STOP


def test_progress_shows_the_plateau_projection(capsys):
    # Part of the run: the projection in the progress text is plateau_eta of the engine's tables
    sim = ha.Simulation(STOP)
    engine = sim._engine(None, False)
    engine.advance(300, 60.0)
    stop = _PlateauStop(STOP)
    assert not stop.reached(engine)
    result = ha.simulation._result_from_tables(engine.tables(), STOP, sim._params_dict,
                                               "checkpoint")
    eta = plateau_eta(result.timeseries, result.events, *ARGS, hold=250.0)
    budget = aggregation_budget(result.timeseries, result.events, *ARGS)
    text = stop.describe(engine)
    assert text.startswith(f" growth {stop.relative:.2f}×peak")
    assert f", plateau ≥ γ̇t {eta.projection.reported_at:.4g} in ≥ " in text
    assert text.endswith(f" (aggregations per window {budget.recent}, test allows "
                         f"{budget.allowed:.2g})")
    # the bar: the projection, not tqdm's time to strain_end
    ha.Simulation(STOP).run(progress=True)
    err = capsys.readouterr().err
    assert "plateau ≥ γ̇t" in err and "<" not in err
