"""Mechanism definitions: implicit equations, and URDF/MJCF + YAML through Pinocchio."""
from .implicit import ImplicitMechanism

__all__ = ["ImplicitMechanism"]
