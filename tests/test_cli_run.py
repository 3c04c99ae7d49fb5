"""Command line: `heteroagg run` (small ballistic run, resume) and `heteroagg plot`."""

import signal
import subprocess
import sys
import time

import heteroagg as ha
from heteroagg import cli
from heteroagg.simulation import without_timings


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "heteroagg.cli", *args], capture_output=True,
                          text=True, timeout=120)


def test_run_and_plot(tmp_path):
    out = tmp_path / "r1"
    p = run_cli("run", "--x-a", "0.85", "--n-particles", "100", "--seed", "1",
                "--strain-end", "5e3", "--model", "ballistic", "--out", str(out),
                "--surface-orientations", "4", "--surface-darts", "500")
    assert p.returncode == 0, p.stderr
    assert "strain_end" in p.stdout
    res = ha.read_results(out)
    assert res.config.x_a == 0.85 and res.seed == 1 and res.complete
    assert (out / cli.CHECKPOINT_NAME).exists()
    # same command again refuses to overwrite the run; --resume returns the finished result
    p = run_cli("run", "--x-a", "0.85", "--seed", "1", "--model", "ballistic", "--out", str(out))
    assert p.returncode == 2 and "--resume" in p.stderr
    p = run_cli("run", "--x-a", "0.85", "--model", "ballistic", "--out", str(out), "--resume")
    assert p.returncode == 0, p.stderr
    again = ha.read_results(out)
    assert again.timeseries.equals(res.timeseries)
    # --resume needs no options: the configuration is the checkpoint's
    p = run_cli("run", "--out", str(out), "--resume")
    assert p.returncode == 0, p.stderr
    assert ha.read_results(out).timeseries.equals(res.timeseries)
    # ... and an option that disagrees with it is an error naming the option, not ignored
    p = run_cli("run", "--seed", "2", "--strain-end", "5e3", "--out", str(out), "--resume")
    assert p.returncode == 2
    assert "--seed 2 (checkpoint: 1)" in p.stderr and "strain-end" not in p.stderr
    # a second realization, then the figures
    out2 = tmp_path / "r2"
    assert cli.main(["run", "--x-a", "0.85", "--n-particles", "100", "--seed", "2",
                     "--strain-end", "5e3", "--model", "ballistic", "--out", str(out2)]) == 0
    figs = tmp_path / "figs"
    assert cli.main(["plot", str(out), str(out2), "--out", str(figs)]) == 0
    names = sorted(f.name for f in figs.iterdir())
    assert names == ["capture_fraction.png", "fig4_monomer_decay.png", "fig5_mean_size.png",
                     "fig6_size_classes.png"]


def test_run_errors(tmp_path):
    p = run_cli("run", "--x-a", "1.5", "--model", "ballistic", "--out", str(tmp_path / "x"))
    assert p.returncode == 2 and "x_a" in p.stderr
    p = run_cli("run", "--x-a", "0.5", "--n-particles", "1", "--model", "sd-dem",
                "--out", str(tmp_path / "y"))
    assert p.returncode == 2 and "n_particles" in p.stderr
    assert cli.main(["plot", str(tmp_path / "nothing")]) == 2
    # a new run needs --x-a; --resume without a checkpoint is a new run
    p = run_cli("run", "--model", "ballistic", "--out", str(tmp_path / "z"), "--resume")
    assert p.returncode == 2 and "--x-a is required" in p.stderr
    assert not (tmp_path / "z").exists()


def test_run_without_terminal_logs_progress_at_checkpoints(tmp_path):
    """No terminal, no bar: every periodic checkpoint logs encounters, strain and ⟨P⟩."""
    out = tmp_path / "batch"
    p = run_cli("run", "--x-a", "0.5", "--n-particles", "2000", "--seed", "3",
                "--strain-end", "2e4", "--model", "ballistic", "--checkpoint-every", "1e-3",
                "--surface-orientations", "2", "--surface-darts", "100", "--out", str(out))
    assert p.returncode == 0, p.stderr
    lines = [s for s in p.stderr.splitlines() if "checkpoint" in s and "<P> =" in s]
    assert lines, p.stderr
    encounters = [int(s.split("encounter ")[1].split(",")[0]) for s in lines]
    assert encounters == sorted(encounters) and encounters[0] > 0
    res = ha.read_results(out)
    assert encounters[-1] <= res.events.height


def test_sigterm_writes_a_checkpoint_and_resume_completes(tmp_path):
    """SIGTERM (a batch scheduler's notice) is handled like Ctrl-C by `heteroagg run`: the
    engine stops within one DEM step, the checkpoint is written, the exit status is 143, and
    --resume then finishes the run with exactly the uninterrupted result."""
    common = ["--x-a", "0.5", "--n-particles", "30", "--seed", "5", "--strain-end", "8e3",
              "--surface-orientations", "2", "--surface-darts", "200"]
    ref = tmp_path / "ref"
    assert run_cli("run", *common, "--out", str(ref)).returncode == 0
    out = tmp_path / "term"
    proc = subprocess.Popen([sys.executable, "-m", "heteroagg.cli", "run", *common,
                             "--checkpoint-every", "1e-3", "--out", str(out)],
                            stderr=subprocess.PIPE, text=True)
    ck = out / cli.CHECKPOINT_NAME
    deadline = time.monotonic() + 60
    while not ck.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "interrupted; checkpoint" in err and ck.exists()
    p = run_cli("run", *common, "--out", str(out), "--resume")
    assert p.returncode == 0, p.stderr
    a, b = ha.read_results(ref), ha.read_results(out)
    for name in ("timeseries", "events", "clusters", "particles"):
        x, y = getattr(a, name), getattr(b, name)
        x, y = without_timings(x), without_timings(y)
        assert x.equals(y), name


def test_resume_takes_a_new_wall_time_limit(tmp_path):
    """The session limit is not part of the run's identity: `--resume --wall-time-limit T`
    replaces the stored one, plain `--resume` keeps it."""
    common = ["--x-a", "0.7", "--n-particles", "200", "--seed", "2", "--strain-end", "1e4",
              "--model", "ballistic", "--surface-orientations", "2", "--surface-darts", "100",
              "--out", str(tmp_path / "r")]
    p = run_cli("run", *common, "--wall-time-limit", "1e-9")
    assert p.returncode == 0 and "wall_time_limit" in p.stdout, p.stderr
    p = run_cli("run", *common, "--resume")
    assert "wall_time_limit" in p.stdout, p.stdout
    p = run_cli("run", *common, "--resume", "--wall-time-limit", "600")
    assert p.returncode == 0 and p.stdout.startswith("strain_end"), p.stdout + p.stderr
    assert ha.read_results(tmp_path / "r").complete


def test_until_plateau_new_and_resumed(tmp_path):
    """`--until-plateau` stops a new run at its plateau sample; given with `--resume` it applies
    to a run started without it. Settings and expected stop as in
    test_simulation_plateau_stop.py (seed 1 passes at its 98th sample)."""
    common = ["--x-a", "0.5", "--n-particles", "400", "--seed", "1", "--strain-end", "1e4",
              "--model", "ballistic", "--sample-every", "5", "--snapshot-every", "50",
              "--surface-orientations", "2", "--surface-darts", "100"]
    plateau = ["--plateau-fraction", "0.7", "--plateau-window", "1000", "--plateau-hold", "250"]
    p = run_cli("run", *common, "--until-plateau", *plateau, "--out", str(tmp_path / "a"))
    assert p.returncode == 0 and p.stdout.startswith("plateau: "), p.stdout + p.stderr
    a = ha.read_results(tmp_path / "a")
    assert a.complete and a.timeseries.height == 98
    assert a.config.stop_at_plateau and a.config.plateau_hold == 250.0
    # started without the stop and cut short at once, then resumed with it
    p = run_cli("run", *common, "--wall-time-limit", "1e-9", "--out", str(tmp_path / "c"))
    assert p.returncode == 0 and "wall_time_limit" in p.stdout, p.stderr
    p = run_cli("run", *common, "--resume", "--wall-time-limit", "600", "--until-plateau",
                *plateau, "--out", str(tmp_path / "c"))
    assert p.returncode == 0 and p.stdout.startswith("plateau: "), p.stdout + p.stderr
    c = ha.read_results(tmp_path / "c")
    assert c.timeseries.equals(a.timeseries)
    assert without_timings(c.events).equals(without_timings(a.events))


def test_plot_reads_the_newer_of_results_and_checkpoint(tmp_path):
    """`heteroagg plot DIR` plots a run that is still going (or was interrupted) from its
    checkpoint when that is newer than the result tables, else from the tables."""
    import os

    from heteroagg.simulation import Simulation, SimulationConfig

    d = tmp_path / "run"
    d.mkdir()
    cfg = SimulationConfig(x_a=0.85, n_particles=60, strain_end=3e3, encounter_model="ballistic",
                           surface_orientations=2, surface_darts=100)
    tables = Simulation(cfg.replace(seed=1)).run()
    tables.write_parquet(d)
    ck = d / cli.CHECKPOINT_NAME
    Simulation(cfg.replace(seed=2)).run(checkpoint=ck)
    parquet = [d / f"{n}.parquet" for n in ("timeseries", "events", "clusters", "particles")]
    t = max(p.stat().st_mtime for p in parquet)
    os.utime(ck, (t + 10, t + 10))
    assert cli._latest_result(d).seed == 2  # checkpoint newer: the run's latest state
    os.utime(ck, (t - 10, t - 10))
    assert cli._latest_result(d).seed == 1  # results newer: the tables
    only_ck = tmp_path / "only_checkpoint"
    only_ck.mkdir()
    os.replace(ck, only_ck / cli.CHECKPOINT_NAME)
    assert cli._latest_result(only_ck).seed == 2
    assert cli.main(["plot", str(only_ck), str(d), "--out", str(tmp_path / "figs"),
                     "--realizations", "--plateau", "--plateau-window", "5000",
                     "--plateau-hold", "1000"]) == 0
    assert (tmp_path / "figs" / "fig5_mean_size.png").is_file()


def test_plot_eq12_efficiency_is_the_runs_unlike_pair(capsys):
    """`heteroagg plot` draws eq 12 with η_AB of the run's own Ψ_A, Ψ_B (and ζ) by default."""
    from types import SimpleNamespace

    cfg = ha.SimulationConfig(x_a=0.85, n_particles=50, seed=1, strain_end=1e3, zeta=1.3)
    phys = ha.PhysicalParams(psi_a=0.030, psi_b=-0.045)
    run = SimpleNamespace(config=cfg, params=phys.to_dict())
    eta = cli._eq12_efficiency(run)
    assert eta == ha.efficiency_map(0.030, -0.045, phys, grid=20, zeta=1.3).efficiency
    assert "Ψ_A = +30 mV, Ψ_B = -45 mV" in capsys.readouterr().err
    # Table 1 (±40 mV, ζ = 1.2): the adaptive map of docs/population.md gives
    # 0.7569 ± 0.0014; the 20×20 midpoint grid is within its discretisation error (≈ 0.012)
    default = SimpleNamespace(config=cfg.replace(zeta=1.2), params=ha.PhysicalParams().to_dict())
    assert abs(cli._eq12_efficiency(default) - 0.7569) < 0.02
    # ballistic runs aggregate at every encounter: no eq 12 curve unless --eta-ab is given
    ballistic = SimpleNamespace(config=cfg.replace(encounter_model="ballistic"),
                                params=phys.to_dict())
    assert cli._eq12_efficiency(ballistic) is None
    assert "no eq 12 curve" in capsys.readouterr().err
