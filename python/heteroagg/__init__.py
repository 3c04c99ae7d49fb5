"""heteroagg: shear-induced heteroaggregation of oppositely charged colloidal particles.

Rejection-free Monte Carlo over binary encounters in simple shear, each encounter resolved by a
discrete element method on Stokesian dynamics (FTS, exact two-sphere lubrication) with DLVO and
adhesive contact forces. All public functions take SI units unless their docstring says otherwise.
"""

from heteroagg import colloid, hydro
from heteroagg._core import HeteroaggError
from heteroagg._core import __version__ as __version__
from heteroagg.config import PhysicalParams, SimulationConfig
from heteroagg.efficiency import EfficiencyMap, efficiency_ab, efficiency_curve, efficiency_map
from heteroagg.encounter import DemOptions, EncounterResult, simulate_encounter
from heteroagg.io import read_results
from heteroagg.simulation import Simulation, SimulationResult, read_checkpoint, run_realizations

__all__ = [
    "DemOptions",
    "EfficiencyMap",
    "EncounterResult",
    "HeteroaggError",
    "PhysicalParams",
    "Simulation",
    "SimulationConfig",
    "SimulationResult",
    "__version__",
    "colloid",
    "efficiency_curve",
    "efficiency_map",
    "efficiency_ab",
    "hydro",
    "simulate_encounter",
    "read_checkpoint",
    "read_results",
    "run_realizations",
]
