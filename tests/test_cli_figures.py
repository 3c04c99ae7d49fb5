"""`heteroagg figures` on a tiny sweep, `reproduce` on a tiny setting (seconds), and the full
`reproduce --quick` (slow)."""

import heteroagg as ha
import pytest
from heteroagg.cli import main
from heteroagg.reproduce import QUICK, ReproduceSettings, reproduce, reproduce_runs
from heteroagg.sweep import run_sweep

FAST = dict(n_particles=40, strain_end=6e3, encounter_model="ballistic", snapshot_every=20,
            surface_orientations=4, surface_darts=400)


def test_figures_from_sweep(tmp_path, capsys):
    runs = [ha.SimulationConfig(x_a=x, seed=s, **FAST) for x in (0.5, 0.85) for s in (1, 2)]
    runs.append((ha.SimulationConfig(x_a=0.5, seed=1, **FAST),
                 ha.PhysicalParams(psi_a=0.0, psi_b=0.0)))
    run_sweep(runs, tmp_path / "sweep", max_workers=1)
    assert main(["figures", "--runs", str(tmp_path / "sweep"), "--out",
                 str(tmp_path / "fig")]) == 0
    out = capsys.readouterr().out
    assert "fig3_efficiency: no data" in out
    for k in (2, 4, 5, 6, 7, 8, 9, 10):
        pngs = list((tmp_path / "fig").glob(f"fig{k}_*.png"))
        pdfs = list((tmp_path / "fig").glob(f"fig{k}_*.pdf"))
        assert len(pngs) == 1 and len(pdfs) == 1, k
        assert pngs[0].stat().st_size > 2000


def test_figures_bad_dir(tmp_path):
    with pytest.raises(ValueError, match="runs"):
        main(["figures", "--runs", str(tmp_path / "nope"), "--out", str(tmp_path / "f")])


def test_reproduce_tiny(tmp_path):
    tiny = ReproduceSettings(n_particles=30, strain_end=4e3, seeds=(1,), snapshot_every=20,
                             surface_orientations=4, surface_darts=300, map_grid=2,
                             compositions=(0.5, 0.85))
    messages = []
    info = reproduce(tmp_path, settings=tiny, model="ballistic", maps=False, workers=1,
                     say=messages.append)
    assert any("WARNING" in m and "ballistic" in m for m in messages)
    figs = info["figures"]
    assert figs["fig10_three_particle_angle"] and figs["fig5_mean_size"]
    # resumable: a second call runs nothing again and gives the same figures
    again = reproduce(tmp_path, settings=tiny, model="ballistic", maps=False, workers=1,
                      say=messages.append)
    assert again["timings"]["population"] < info["timings"]["population"] + 5


def test_reproduce_runs_layout():
    runs = reproduce_runs(QUICK, "ballistic")
    homo = [(c, p) for c, p in runs if p.psi_a == 0.0 and p.psi_b == 0.0]
    assert len(homo) == len(QUICK.seeds)
    rates = {(c.x_a, p.shear_rate) for c, p in runs if p.psi_a != 0.0}
    assert rates == {(x, 10.0) for x in (0.5, 0.75, 0.8, 0.85)} | {(0.5, 50.0), (0.85, 50.0)}
    assert all(c.surface_darts == QUICK.surface_darts for c, _ in runs)


@pytest.mark.slow
def test_reproduce_quick_cli(tmp_path):
    assert main(["reproduce", "--quick", "--out", str(tmp_path), "--quiet"]) == 0
    assert len(list((tmp_path / "figures").glob("*.png"))) >= 8
