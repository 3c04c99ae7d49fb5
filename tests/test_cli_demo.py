"""The quickstart job (`heteroagg demo`) on reduced settings: it runs end to end, writes its files,
and the relative-motion functions it prints agree with the independent Batchelor–Green table."""

import subprocess
import sys

import numpy as np
from heteroagg.demo import relative_motion_functions, run_demo


def test_relative_motion_functions_match_reference(reference):
    ref = reference("relative_motion_equal.csv")
    got = relative_motion_functions(ref["s"])
    # The table has five decimals: rounding error ≤ 5e-6; allow 2e-5.
    for key in ("A", "B", "G", "H"):
        np.testing.assert_allclose(got[key], ref[key], atol=2e-5, err_msg=key)


def test_demo_runs_and_writes_outputs(tmp_path):
    out = tmp_path / "demo"
    res = run_demo(out, grid=4, n_particles=12, strain_end=300.0, threads=1)
    for name in ("pair_potentials.png", "relative_motion.png", "efficiency_map.png",
                 "efficiency_map.parquet", "size_classes.png"):
        assert (out / name).stat().st_size > 0, name
    assert (out / "run_xa085").is_dir()
    assert 0.0 <= res["efficiency"] <= 1.5
    assert res["mean_size"] >= 1.0


def test_demo_cli_help():
    r = subprocess.run([sys.executable, "-m", "heteroagg.cli", "demo", "--help"],
                       capture_output=True, text=True, check=True)
    assert "--grid" in r.stdout
