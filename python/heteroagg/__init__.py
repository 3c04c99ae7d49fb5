"""heteroagg: shear-induced heteroaggregation of oppositely charged colloidal particles.

Rejection-free Monte Carlo over binary encounters in simple shear, each encounter resolved by a
discrete element method on Stokesian dynamics (FTS, exact two-sphere lubrication) with DLVO and
adhesive contact forces. All public functions take SI units unless their docstring says otherwise.
"""

from heteroagg import colloid
from heteroagg._core import HeteroaggError
from heteroagg._core import __version__ as __version__
from heteroagg.config import PhysicalParams

__all__ = ["HeteroaggError", "PhysicalParams", "__version__", "colloid"]
