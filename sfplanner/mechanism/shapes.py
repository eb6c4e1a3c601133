"""Stand-in visual geometry for a model whose meshes are missing: spheres and rods."""
from __future__ import annotations

from typing import Any

import numpy as np

from .joints import joint_frame


def simple_shapes(pin: Any, model: Any) -> Any:
    """Spheres at the joints and rods to the child joints (a ``pin.GeometryModel``)."""
    import coal

    geom = pin.GeometryModel()
    joint_color = np.array([0.85, 0.45, 0.1, 1.0])  # orange joints, grey rods: visible on any background
    rod_color = np.array([0.55, 0.58, 0.62, 1.0])
    for j in range(1, model.njoints):
        pf = joint_frame(model, j)
        sphere = pin.GeometryObject(f"{model.names[j]}_sphere", j, pf, pin.SE3.Identity(), coal.Sphere(0.004))
        sphere.meshColor = joint_color
        geom.addGeometryObject(sphere)
        for c in range(1, model.njoints):
            if model.parents[c] != j:
                continue
            p = np.array(model.jointPlacements[c].translation)
            L = float(np.linalg.norm(p))
            if L < 1e-9:
                continue
            z = p / L
            x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
            x /= np.linalg.norm(x)
            R = np.column_stack([x, np.cross(z, x), z])
            rod = pin.GeometryObject(f"{model.names[j]}_to_{model.names[c]}", j, pf, pin.SE3(R, 0.5 * p),
                                     coal.Cylinder(0.002, L))
            rod.meshColor = rod_color
            geom.addGeometryObject(rod)
    return geom
