"""The atlas of a manifold: polytopes, charts, and the atlas itself (paper Sec. III-B)."""
from .atlas import Atlas
from .polytope import Polytope

__all__ = ["Atlas", "Polytope"]
