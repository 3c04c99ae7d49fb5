"""The checkpoints of the long realizations kept in runs/ (runs/README.md) stay readable by this
build and hold the configuration the README gives, so the measurement they carry can go on."""

from pathlib import Path

import heteroagg as ha
import numpy as np
import pytest

RUNS = Path(__file__).resolve().parent.parent / "runs"
CHECKPOINTS = sorted(RUNS.glob("plateau_085_s*/checkpoint.hamc"))


@pytest.mark.skipif(not CHECKPOINTS, reason="no long-run checkpoints in runs/")
@pytest.mark.parametrize("path", CHECKPOINTS, ids=lambda p: p.parent.name)
def test_long_run_checkpoint_reads_with_its_configuration(path):
    res, progress = ha.read_checkpoint(path)
    c = res.config
    seed = int(path.parent.name.rsplit("_s", 1)[1])
    assert (c.x_a, c.n_particles, c.seed, c.encounter_model) == (0.85, 200, seed, "sd-dem")
    assert (c.encounter_tolerance, c.strain_end, c.snapshot_every) == (4e-4, 3e5, 500)
    assert (c.surface_orientations, c.surface_darts) == (20, 4000)
    assert res.stop_reason in ("checkpoint", "plateau")
    ev = res.events
    assert ev.height == progress["encounters"] > 0
    # every encounter of these runs has its CPU time (the engine time of the measurement)
    cpu = ev["cpu_time"].to_numpy()
    assert np.all(np.isfinite(cpu) & (cpu >= 0.0))
    assert np.all(np.diff(ev["strain"].to_numpy()) > 0.0)
