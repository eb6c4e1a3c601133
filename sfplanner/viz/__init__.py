"""Visualization of mechanisms, paths and atlases (optional extras).

* :func:`show` - live meshcat viewer playing a path (needs only meshcat).
* :func:`export_html` - one self-contained animated HTML file (needs only meshcat).
* :func:`plot_atlas`, :func:`plot_workspace`, :func:`plot_snapshots` - matplotlib figures (extra ``plot``);
  matplotlib is imported only when one of them is called.
"""
from __future__ import annotations

from .html_export import export_html
from .meshcat_scene import SceneInfo, show
from .plots import plot_atlas, plot_snapshots, plot_workspace, sample_singular_points

__all__ = ["show", "export_html", "plot_atlas", "plot_workspace", "plot_snapshots", "sample_singular_points",
           "SceneInfo"]
