"""`heteroagg status` and `heteroagg.read_checkpoint`: the state of runs from their checkpoints."""

import heteroagg as ha
import pytest
from _resume import interrupt_after_first_chunk
from heteroagg import cli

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
    assert res.events.drop("wall_time").equals(complete.events.drop("wall_time").head(300))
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
    assert len(lines) == 8, out
    assert "x_A = 0.7, N0 = 400, seed 4, ballistic" in lines[0]
    assert lines[1].strip().startswith(f"resumable: {partial} encounters")
    assert lines[5].strip().startswith(f"complete (strain_end): {complete.events.height} "
                                       "encounters")
    assert "of 1.5e+04 (" in lines[5] and "checkpoint written" in lines[6]
    # the growth line agrees with analysis.relative_growth_rate / plateau_onset
    ts = complete.timeseries
    rel = ha.analysis.relative_growth_rate(ts, 3000.0)[1][-1]
    assert cli.main(["status", str(d / "complete"), "--window", "3000", "--fraction", "0.5",
                     "--hold", "1000"]) == 0
    growth = capsys.readouterr().out.splitlines()[-1].strip()
    assert growth.startswith(f"growth of <P> over windows of 3e+03: last window {rel:.2f} of ")
    onset = ha.analysis.plateau_onset(ts, 0.5, 3000.0, hold=1000.0)
    assert growth.endswith(f"plateau from γ̇t = {onset:.4g}" if onset is not None
                           else "no plateau (rate ≤ 0.5 of peak, held 1e+03)")


def test_status_errors(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    bad = tmp_path / "bad.hamc"
    bad.write_bytes(b"not a checkpoint")
    assert cli.main(["status", str(tmp_path / "empty"), str(bad)]) == 2
    err = capsys.readouterr().err
    assert "empty: error: checkpoint: no file" in err
    assert "bad.hamc: error:" in err
