"""`SimulationConfig.encounter_tolerance`: the DEM step tolerance of Monte Carlo encounters
reaches the engine, is validated, and enters the run identity only away from its default."""

import json

import heteroagg as ha
import pytest
from heteroagg import sweep
from heteroagg.config import DEFAULT_ENCOUNTER_TOLERANCE
from heteroagg.simulation import without_timings

CFG = ha.SimulationConfig(x_a=0.5, n_particles=20, seed=3, max_encounters=4, strain_end=1e5,
                          surface_orientations=2, surface_darts=100)


def test_a_looser_tolerance_takes_fewer_steps_on_the_same_encounter():
    base = ha.Simulation(CFG).run().events
    loose = ha.Simulation(CFG.replace(encounter_tolerance=4e-4)).run().events
    # The first encounter has the same input in both runs (the random streams are
    # counter-based): same pair and offsets, so the same physics at another step size.
    for col in ("id_i", "id_j", "offset_x", "offset_y", "outcome"):
        assert loose[col][0] == base[col][0], col
    s0, s1 = int(base["steps"][0]), int(loose["steps"][0])
    # Steps go as tol^(-1/2) where the absolute tolerance sets them (ratio 1/2 for 4×) and do
    # not change where the gap criterion does: the ratio lies between (179 → 121 measured).
    assert 0.45 * s0 <= s1 < 0.9 * s0, (s0, s1)
    # the encounter ends at the same strain to within the step size
    assert loose["encounter_strain"][0] == pytest.approx(base["encounter_strain"][0], rel=0.01)


def test_identity_changes_only_away_from_the_default(tmp_path):
    params = ha.PhysicalParams()
    core = ha.Simulation(CFG, params)._core_config
    # at the default, the engine identity is what it was before the field existed
    assert json.loads(core["model_params"]) == params.to_dict()
    assert core["physical"]["encounter_tolerance"] == DEFAULT_ENCOUNTER_TOLERANCE
    assert "encounter_tolerance" not in sweep._identity_dicts(CFG, params)["config"]
    loose = CFG.replace(encounter_tolerance=4e-4)
    assert json.loads(ha.Simulation(loose, params)._core_config["model_params"]) == {
        **params.to_dict(), "encounter_tolerance": 4e-4}
    assert sweep.run_id(loose, params) != sweep.run_id(CFG, params)
    # a checkpoint resumes only under its own tolerance
    ck = tmp_path / "run.ckpt"
    done = ha.Simulation(CFG).run(checkpoint=ck)
    with pytest.raises(ValueError, match="different configuration.*model_params"):
        ha.Simulation(loose).run(checkpoint=ck, resume=True)
    res = ha.Simulation(CFG).run(checkpoint=ck, resume=True)
    assert without_timings(res.events).equals(without_timings(done.events))


@pytest.mark.parametrize("bad", [0.0, -1e-4, 0.02, float("nan"), "1e-4", None])
def test_bad_tolerance_names_the_field(bad):
    with pytest.raises(ValueError, match="encounter_tolerance"):
        CFG.replace(encounter_tolerance=bad)


def test_command_line_option(tmp_path):
    from heteroagg import cli

    out = tmp_path / "run"
    assert cli.main(["run", "--x-a", "0.5", "--n-particles", "20", "--seed", "3",
                     "--max-encounters", "2", "--strain-end", "1e5", "--surface-orientations",
                     "2", "--surface-darts", "100", "--encounter-tolerance", "4e-4",
                     "--out", str(out)]) == 0
    res = ha.read_results(out)
    assert res.config.encounter_tolerance == 4e-4
    loose = ha.Simulation(CFG.replace(max_encounters=2, encounter_tolerance=4e-4)).run()
    assert res.events["steps"].to_list() == loose.events["steps"].to_list()
    # resumed with another tolerance: an error naming the option
    assert cli.main(["run", "--out", str(out), "--resume", "--encounter-tolerance",
                     "1e-4"]) == 2
