"""The README's Python examples run as written, at reduced sizes, so that the documented API
cannot drift from the package. Each reduction below must find its text in the README: an
edited example fails here until the test is updated with it."""

import os
import re
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

README = Path(__file__).resolve().parents[1] / "README.md"

#: (README text, reduced text): sizes a test can afford; the calls are unchanged.
REDUCTIONS = {
    1: [("n_particles=200, seed=1, strain_end=2e4",
         "n_particles=60, seed=1, strain_end=3000.0, snapshot_every=20"),
        ("grid=20)", "grid=6)"),
        ("seeds=range(5)", "seeds=range(2)"),
        ("strain_end=1e6, stop_at_plateau=True",
         "strain_end=6000.0, stop_at_plateau=True, plateau_window=1000.0, plateau_hold=500.0"),
        ],
    2: [("fractal_dimension(res.clusters, p_min=10)", "fractal_dimension(res.clusters, p_min=2)")],
    3: [("sweep.paper_sweep()",
         "sweep.paper_sweep(strain_end=200.0, n_particles=30, encounter_model='ballistic', "
         "seeds=[1])")],
}

#: Names a later block takes from the reader's session: the largest cluster of the last snapshot
#: of the first block's run (read back from its Parquet files).
PRELUDE = {2: (
    "snap = same.particles.filter(same.particles['snapshot'] == same.particles['snapshot'].max())\n"
    "big = snap.group_by('id').len().sort('len').tail(1)['id'][0]\n"
    "cl = snap.filter(snap['id'] == big)\n"
    "pos = cl.select('x', 'y', 'z').to_numpy()\n"
    "types = cl['type'].to_numpy()\n"
    "radius = 1.0\n")}


def python_blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_every_block_is_covered():
    assert len(python_blocks()) == len(REDUCTIONS)


def reduced(k, code):
    for old, new in REDUCTIONS[k]:
        assert old in code, f"README block {k} no longer contains {old!r}"
        code = code.replace(old, new)
    return code


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """The README's blocks run one after the other in one namespace, as a reader would."""
    cwd = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("readme"))
    try:
        ns: dict = {}
        for k, code in enumerate(python_blocks(), start=1):
            exec(compile(PRELUDE.get(k, "") + reduced(k, code), f"README block {k}", "exec"), ns)
        yield ns, Path.cwd()
    finally:
        os.chdir(cwd)


def test_readme_examples_run(session):
    ns, cwd = session
    res, same = ns["res"], ns["same"]
    # the first block's objects are what its comments say they are
    assert 0.0 <= ns["m"].efficiency <= 1.2**3 and (cwd / "map.parquet").is_file()
    assert 0.0 < ns["ha"].efficiency_ab(ns["phys"], grid=6) <= 1.2**3  # ζ³: the whole disk
    assert same.timeseries.height > 0 and (cwd / "run_085").is_dir()
    assert len(ns["runs"]) == 2 and {r.config.seed for r in ns["runs"]} == {0, 1}
    assert res.stop_reason in ("plateau", "strain_end")
    assert ns["faster"].encounter_tolerance == 4e-4
    # the structure block ran on a real cluster, the sweep block wrote Parquet files
    assert len(ns["pos"]) >= 2 and same.particles.height > 0
    assert ns["ts"].collect().height > 0
