"""sfplanner: singularity-free path planning for closed-chain manipulators.

After Bohigas, Henderson, Ros, Manubens and Porta, IEEE T-RO 2013.
"""
from .atlas import Atlas
from .errors import MechanismError, NumericalError, QueryError, SfPlannerError
from .manifold import Manifold
from .mechanism.implicit import ImplicitMechanism
from .options import AtlasOptions, QueryOptions
from .path import PlanResult, verify_path
from .planner import build_atlas, plan

try:  # visualization: meshcat (a dependency) for show/export_html; matplotlib (extra "plot") is
    # imported only when plot_atlas/plot_workspace are called, so this works without it.
    from .viz import export_html, plot_atlas, plot_workspace, show
except ImportError:  # pragma: no cover - meshcat/umsgpack missing
    pass

__all__ = [
    "Atlas", "AtlasOptions", "ImplicitMechanism", "Manifold", "MechanismError", "NumericalError",
    "PlanResult", "QueryError", "QueryOptions", "SfPlannerError", "build_atlas", "plan", "verify_path",
]
if "show" in globals():
    __all__ += ["export_html", "plot_atlas", "plot_workspace", "show"]
__version__ = "0.1.0"
