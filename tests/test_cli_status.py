"""`heteroagg status` and `heteroagg.read_checkpoint`: the state of runs from their checkpoints."""

import heteroagg as ha
import pytest
from _resume import interrupt_after_first_chunk
from heteroagg import cli
from heteroagg.simulation import without_timings

CFG = ha.SimulationConfig(x_a=0.7, n_particles=400, seed=4, strain_end=1.5e4,
                          encounter_model="ballistic", surface_orientations=2, surface_darts=100)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("status")
    # a Ctrl-C after the first chunk of 300 encounters leaves a resumable checkpoint
    seen = interrupt_after_first_chunk(CFG, d / "partial" / cli.CHECKPOINT_NAME, 300)
    complete = ha.Simulation(CFG).run(checkpoint=d / "complete" / cli.CHECKPOINT_NAME)
    return d, seen[0], complete


def test_read_checkpoint_gives_the_stored_state(runs):
    d, partial, complete = runs
    assert partial == 300
    res, p = ha.read_checkpoint(d / "partial" / cli.CHECKPOINT_NAME)
    assert res.stop_reason == "checkpoint" and p["done"] is None
    assert p["encounters"] == res.events.height == partial
    assert p["strain"] == res.events["strain"][-1]
    # the stored events are the first 300 of the uninterrupted run
    assert without_timings(res.events).equals(without_timings(complete.events).head(300))
    assert p["aggregation_events"] == (res.events["outcome"] == "aggregated").sum()
    res, p = ha.read_checkpoint(d / "complete" / cli.CHECKPOINT_NAME)
    assert res.stop_reason == p["done"] == "strain_end"
    assert res.timeseries.equals(complete.timeseries)
    # the time series of a completed run ends with the exact final state
    assert p["mean_size"] == res.timeseries["mean_size"][-1]
    assert p["n_aggregates"] == res.timeseries["n_aggregates"][-1]
    sizes = res.particles.filter(res.particles["snapshot"] == res.particles["snapshot"].max())
    assert p["largest"] >= sizes.group_by("id").len()["len"].max()


def test_status_command(runs, capsys):
    d, partial, complete = runs
    assert cli.main(["status", str(d / "partial"), str(d / "complete")]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    # a resumable run has two more lines, the aggregation budget and the plateau projection;
    # a complete one has not
    assert len(lines) == 12, out
    assert "x_A = 0.7, N0 = 400, seed 4, ballistic" in lines[0]
    assert lines[1].strip().startswith(f"resumable: {partial} encounters")
    res, _ = ha.read_checkpoint(d / "partial" / cli.CHECKPOINT_NAME)
    b = ha.analysis.aggregation_budget(res.timeseries, res.events, 0.1, None)
    assert lines[5].strip() == (
        f"aggregation budget: ≤ {b.allowed:.3g} aggregations per {b.window:.3g} of strain keep "
        f"the growth at 0.1 of its peak (<P> rises {b.step:.3g} with each); the last "
        f"{b.window:.3g} had {b.recent}")
    assert lines[6].strip().startswith("if it aggregates no more: plateau onset γ̇t = ")
    assert lines[8].strip().startswith(f"complete (strain_end): {complete.events.height} "
                                       "encounters")
    assert "of 1.5e+04 (" in lines[8] and "checkpoint written" in lines[9]
    # the capture line: analysis.capture_fraction of the first and last tenth of the run
    ev = complete.events
    end = float(ev["strain"].max())
    w = end / 10.0
    t = ha.analysis.capture_fraction(ev, [0.0, w, end - w, end * (1 + 1e-12)], "A")
    (n0, k0), (n1, k1) = (t.row(i)[2:4] for i in (0, 2))
    assert n0 > 0 and n1 > 0
    assert lines[11].strip() == (f"A monomers captured by clusters: {k0} of {n0} "
                                 f"({k0 / n0:.2g}) in the first {w:.3g} of strain, {k1} of {n1} "
                                 f"({k1 / n1:.2g}) in the last")
    assert "aggregates no more" not in out.split("complete (strain_end)")[1]
    # the growth line agrees with analysis.relative_growth_rate / plateau_reached
    ts = complete.timeseries
    rel = ha.analysis.relative_growth_rate(ts, 3000.0)[1][-1]
    assert cli.main(["status", str(d / "complete"), "--window", "3000", "--fraction", "0.5",
                     "--hold", "1000"]) == 0
    growth = capsys.readouterr().out.splitlines()[-2].strip()
    assert growth.startswith(f"growth of <P> over windows of 3e+03: last window {rel:.2f} of ")
    onset = ha.analysis.plateau_reached(ts, 0.5, 3000.0, hold=1000.0)
    assert growth.endswith(f"plateau from γ̇t = {onset:.4g}" if onset is not None
                           else "no plateau (rate ≤ 0.5 of peak, held 1e+03)")


def test_status_plateau_projection(runs, capsys):
    d, partial, complete = runs
    res, p = ha.read_checkpoint(d / "partial" / cli.CHECKPOINT_NAME)
    assert cli.main(["status", str(d / "partial"), "--window", "500", "--hold", "4000"]) == 0
    line = capsys.readouterr().out.splitlines()[-1].strip()
    proj = ha.analysis.earliest_plateau(res.timeseries, 0.1, 500.0, hold=4000.0)
    assert proj.reported_at == proj.onset + 4000.0
    assert line.startswith(f"if it aggregates no more: plateau onset γ̇t = {proj.onset:.4g}, "
                           f"reported from γ̇t = {proj.reported_at:.4g} (")
    # the cost: engine (CPU) seconds per unit strain over the last window, times the strain to go
    end = p["strain"]
    ev = res.events.filter(res.events["strain"] > end - 500.0)
    assert ev["cpu_time"].is_finite().all()
    cost = float(ev["cpu_time"].sum()) / 500.0
    more = proj.reported_at - end
    assert f"{more:.3g} more strain, " in line
    assert line.endswith(f"at the {cost:.3g} s per unit strain of the last 500)")


def test_status_of_a_run_stopped_at_its_plateau(tmp_path, capsys):
    # the stop of test_simulation_plateau_stop.py: seed 1 passes at its 98th sample
    cfg = ha.SimulationConfig(x_a=0.5, n_particles=400, seed=1, strain_end=1e4,
                              encounter_model="ballistic", sample_every=5, snapshot_every=50,
                              surface_orientations=2, surface_darts=100, stop_at_plateau=True,
                              plateau_fraction=0.7, plateau_window=1000.0, plateau_hold=250.0)
    res = ha.Simulation(cfg).run(checkpoint=tmp_path / cli.CHECKPOINT_NAME)
    assert res.stop_reason == "plateau"
    assert cli.main(["status", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 5, lines  # no projection line
    # ballistic: every encounter aggregates; the capture line uses the run's plateau window
    assert lines[4].strip().startswith("A monomers captured by clusters: ")
    assert "(1) in the first 1e+03 of strain" in lines[4] and lines[4].endswith("(1) in the last")
    assert lines[1].strip().startswith(f"complete (plateau): {res.events.height} encounters")
    # the growth line uses the run's own plateau settings
    onset = ha.analysis.plateau_reached(res.timeseries, 0.7, 1000.0, hold=250.0)
    assert lines[3].strip().startswith("growth of <P> over windows of 1e+03: ")
    assert lines[3].strip().endswith(f"plateau from γ̇t = {onset:.4g}")


def test_status_errors(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    bad = tmp_path / "bad.hamc"
    bad.write_bytes(b"not a checkpoint")
    assert cli.main(["status", str(tmp_path / "empty"), str(bad)]) == 2
    err = capsys.readouterr().err
    assert "empty: error: checkpoint: no file" in err
    assert "bad.hamc: error:" in err
