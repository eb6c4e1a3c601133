"""sfplanner: singularity-free path planning for closed-chain manipulators.

After Bohigas, Henderson, Ros, Manubens and Porta, IEEE T-RO 2013.
"""
from .atlas import Atlas
from .errors import MechanismError, NumericalError, QueryError, SfPlannerError
from .manifold import Manifold
from .mechanism.implicit import ImplicitMechanism
from .mechanism.pinocchio_model import Mechanism, MechanismWarning, load_mechanism
from .options import AtlasOptions, QueryOptions
from .path import PlanResult, verify_path
from .planner import build_atlas, plan

__all__ = [
    "Atlas", "AtlasOptions", "ImplicitMechanism", "Manifold", "Mechanism", "MechanismError", "MechanismWarning",
    "NumericalError", "load_mechanism",
    "PlanResult", "QueryError", "QueryOptions", "SfPlannerError", "build_atlas", "plan", "verify_path",
]
__version__ = "0.1.0"
