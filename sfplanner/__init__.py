"""sfplanner: singularity-free path planning for closed-chain manipulators.

After Bohigas, Henderson, Ros, Manubens and Porta, *Planning Singularity-free Paths on
Closed-Chain Manipulators*, IEEE T-RO 2013.

Typical use::

    import sfplanner as sf
    mech = sf.load_mechanism("urdf/3rrr.yaml")          # or sf.ImplicitMechanism(phi, ...)
    res = sf.plan(mech, q_start, q_goal, b_max=3.333, r=0.2, fixed={"theta": 0.0})
    sf.export_html(mech, res, "path.html")
"""
from .atlas import Atlas
from .errors import InternalError, MechanismError, NumericalError, QueryError, SfPlannerError
from .manifold import Manifold
from .mechanism.implicit import ImplicitMechanism
from .mechanism.pinocchio_model import Mechanism, MechanismWarning, load_mechanism
from .options import AtlasOptions, QueryOptions
from .path import PlanResult, verify_path
from .planner import build_atlas, plan
from .sweep import SweepResult, sweep, sweep_grid  # sf.sweep is the function (the module: sys.modules["sfplanner.sweep"])

#: Loaded on first use (PEP 562), so that ``import sfplanner`` loads no viewer code.
_VIZ = ("export_html", "plot_atlas", "plot_workspace", "show")
#: Submodules reachable as attributes (``sf.paper.sinusoid()``), imported on first use.
_SUBMODULES = ("paper", "demos", "stewart")


def __getattr__(name: str):
    if name in _VIZ:
        from . import viz

        return getattr(viz, name)
    if name in _SUBMODULES:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'sfplanner' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_VIZ) | set(_SUBMODULES))

__all__ = [
    "Atlas", "AtlasOptions", "ImplicitMechanism", "InternalError", "Manifold", "Mechanism", "MechanismError",
    "MechanismWarning", "NumericalError", "PlanResult", "QueryError", "QueryOptions", "SfPlannerError",
    "SweepResult", "build_atlas", "export_html", "load_mechanism", "plan", "plot_atlas", "plot_workspace", "show",
    "sweep", "sweep_grid", "verify_path",
]
__version__ = "0.1.0"
