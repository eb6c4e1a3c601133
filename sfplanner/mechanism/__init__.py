"""Mechanism definitions: implicit equations, and URDF/MJCF + YAML through Pinocchio."""
from .implicit import ImplicitMechanism
from .loader import MechanismWarning, load_mechanism
from .pinocchio_model import Mechanism
from .spec import MechanismSpec, read_spec
from . import threerrr

__all__ = ["ImplicitMechanism", "Mechanism", "MechanismWarning", "MechanismSpec", "load_mechanism",
           "read_spec", "threerrr"]
