"""sfplanner: singularity-free path planning for closed-chain manipulators."""
from .errors import MechanismError, NumericalError, QueryError, SfPlannerError
from .mechanism.implicit import ImplicitMechanism

__all__ = ["ImplicitMechanism", "SfPlannerError", "MechanismError", "QueryError", "NumericalError"]
__version__ = "0.1.0"
