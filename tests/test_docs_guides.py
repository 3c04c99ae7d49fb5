"""The Python examples of docs/sweeps.md and docs/figures.md run as written, at reduced sizes,
each as a script (the sweeps start worker processes, which needs ``__main__``) in one working
directory and in the order of the guides, since the later examples read what the earlier ones
wrote. Each reduction must find its text: an edited example fails here until the test follows.
The SLURM example needs a batch system and is only checked to be the one left out."""

import re
import subprocess
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"
SMALL_SWEEP = ("paper_sweep(strain_end=3000.0, n_particles=100, encounter_model='ballistic', "
               "seeds=[1], snapshot_every=20, surface_orientations=2, surface_darts=200)")

#: (guide, block number from 1): [(text, reduced text)], or None for a block not run.
REDUCTIONS = {
    ("sweeps.md", 1): [("strain_end=2e4,", "strain_end=2e3,")],
    ("sweeps.md", 2): [("paper_sweep(strain_end=2e4)", SMALL_SWEEP)],
    ("sweeps.md", 3): [],
    ("sweeps.md", 4): [('paper_sweep(strain_end=2e4, encounter_model="ballistic")', SMALL_SWEEP)],
    ("sweeps.md", 5): None,
    ("figures.md", 1): [],
    ("figures.md", 2): [("strain_end=2e4,", "strain_end=5e3,")],
}


def blocks(guide):
    return re.findall(r"```python\n(.*?)```", (DOCS / guide).read_text(), flags=re.S)


def test_every_block_is_covered():
    for guide in ("sweeps.md", "figures.md"):
        keys = sorted(k for g, k in REDUCTIONS if g == guide)
        assert keys == list(range(1, len(blocks(guide)) + 1)), guide
    assert "SLURMCluster" in blocks("sweeps.md")[4]


def test_guide_examples_run(tmp_path):
    for (guide, k), reductions in REDUCTIONS.items():
        if reductions is None:
            continue
        code = blocks(guide)[k - 1]
        for old, new in reductions:
            assert old in code, f"{guide} block {k} no longer contains {old!r}"
            code = code.replace(old, new)
        script = tmp_path / f"{Path(guide).stem}_{k}.py"
        script.write_text("import matplotlib\nmatplotlib.use('Agg')\n" + code)
        p = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                           text=True, timeout=600)
        assert p.returncode == 0, f"{guide} block {k}:\n{p.stderr[-3000:]}"
    # what the examples promise to leave behind
    assert (tmp_path / "sweep-out").is_dir() and (tmp_path / "paper-out").is_dir()
    assert any((tmp_path / "figs").iterdir())
