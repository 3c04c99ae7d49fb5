"""The paper's sweep definition and the ``heteroagg sweep paper`` command."""

from collections import Counter

import pytest
from heteroagg.cli import main
from heteroagg.config import PhysicalParams, SimulationConfig
from heteroagg.sweep import load_sweep, paper_sweep, run_id, sweep_status


def test_paper_sweep_set():
    runs = paper_sweep(strain_end=3e4)
    assert len(runs) == 30
    cases = Counter((c.x_a, p.shear_rate) for c, p in runs)
    assert cases == {
        (0.50, 10.0): 5,
        (0.75, 10.0): 5,
        (0.80, 10.0): 5,
        (0.85, 10.0): 5,
        (0.50, 50.0): 5,
        (0.85, 50.0): 5,
    }
    for cfg, phys in runs:
        assert isinstance(cfg, SimulationConfig)
        assert cfg.n_particles == 200 and cfg.encounter_model == "sd-dem"
        assert cfg.strain_end == 3e4 and cfg.volume_fraction == 1e-4
        # Table 1 everywhere except the shear rate
        assert phys == PhysicalParams(shear_rate=phys.shear_rate)
    for case in cases:
        assert sorted(c.seed for c, p in runs if (c.x_a, p.shear_rate) == case) == [1, 2, 3, 4, 5]
    assert len({run_id(c, p) for c, p in runs}) == 30

    small = paper_sweep(n_particles=20, encounter_model="ballistic", seeds=[7])
    assert len(small) == 6
    assert {c.n_particles for c, _ in small} == {20}
    assert {c.strain_end for c, _ in small} == {SimulationConfig().strain_end}
    with pytest.raises(ValueError, match="seeds"):
        paper_sweep(seeds=[])
    with pytest.raises(ValueError, match="encounter_model"):
        paper_sweep(encounter_model="magic")


def test_cli_sweep_paper(tmp_path, capsys):
    out = tmp_path / "paper"
    argv = ["sweep", "paper", "--out", str(out), "--model", "ballistic", "--n-particles", "20",
            "--strain-end", "2e4", "--seeds", "1", "--workers", "2", "--no-progress"]
    assert main(argv) == 0
    assert "6/6 runs finished" in capsys.readouterr().out
    status = sweep_status(out)
    assert status.height == 6 and (status["status"] == "done").all()
    keys = set(load_sweep(out).select("x_a", "shear_rate").unique().collect().iter_rows())
    assert keys == {(0.5, 10.0), (0.75, 10.0), (0.8, 10.0), (0.85, 10.0), (0.5, 50.0),
                    (0.85, 50.0)}
    assert main(argv) == 0  # rerun: everything is skipped
    assert "6/6 runs finished" in capsys.readouterr().out
    assert main(argv[:-3] + ["--seeds", "0"]) == 2
    assert "--seeds" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["sweep", "paper", "--model", "ballistic"])  # --out is required


def test_cli_sweep_paper_until_plateau(tmp_path, capsys):
    """`--until-plateau` gives every run SimulationConfig.stop_at_plateau (its default
    settings); the sweep's runs are then those of paper_sweep(stop_at_plateau=True)."""
    from heteroagg.sweep import manifest_path

    out = tmp_path / "paper"
    argv = ["sweep", "paper", "--out", str(out), "--model", "ballistic", "--n-particles", "20",
            "--strain-end", "2e3", "--seeds", "1", "--workers", "2", "--no-progress",
            "--until-plateau"]
    assert main(argv) == 0
    assert "6/6 runs finished" in capsys.readouterr().out
    runs = paper_sweep(strain_end=2e3, n_particles=20, encounter_model="ballistic", seeds=[1],
                       stop_at_plateau=True)
    assert all(c.stop_at_plateau and c.plateau_hold == 2e4 for c, _ in runs)
    for c, p in runs:
        assert manifest_path(out, run_id(c, p)).is_file()
        assert run_id(c, p) != run_id(c.replace(stop_at_plateau=False), p)
