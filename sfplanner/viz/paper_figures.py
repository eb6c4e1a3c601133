"""Re-draw the paper's figures with sfplanner (Bohigas et al., IEEE T-RO 2013).

    python -m sfplanner.viz.paper_figures [--html] [--only fig8,fig11,fig12] [OUTDIR]
                                                     (default OUTDIR: ./sfplanner-figures)

writes

* ``fig8_sinusoid.png`` - Sec. IV-A, Fig. 8: the paths found on the sinusoid when neglecting
  (left) and avoiding (right) singularities, over the explored charts, with sampled singular
  points in red, projected on (q2, q3).
* ``fig11_3rrr.png`` - Sec. IV-B, Fig. 11: the 3-RRR with theta = 0, query P_s = (0.4, -0.6),
  P_g = (1.4, 1.5) in the (+,+,+) mode.  Left: singularity-free workspace (the exhaustive atlas,
  grey), the charts the query explored (blue edges inside D, red outside), the path in green,
  sampled singular points in red.  Right: the exhaustive atlas's chart centers over (x, y, b).
* ``fig12_3rrr_snapshots.png`` - Fig. 12: the 3-RRR changing working mode, from P_s = (-0.3, -0.9),
  theta = 0, mode (+,-,-) to P_g = (0.5, 1.9), theta = -pi/2, mode (-,+,-), in nine snapshots.
* with ``--html``: ``fig8_sinusoid.html``, ``fig11_3rrr.html``, ``fig12_3rrr.html``, the animated
  standalone pages (1-2 MB each, so not kept in the repository).

Everything comes from the public API (``sf.plan``, ``sf.build_atlas``, ``plot_atlas``,
``plot_workspace``, ``export_html``); it takes about two minutes.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]


def fig8(outdir: Path, html: bool = False) -> None:
    import matplotlib.pyplot as plt

    import sfplanner as sf
    from sfplanner.viz import export_html, plot_atlas

    from sfplanner import paper

    query = paper.QUERIES["sinusoid"]
    mech = query.load_mechanism()
    qs, qg = query.configurations(mech)
    free = sf.plan(mech, qs, qg, avoid_singularities=False, **query.options)
    avoid = sf.plan(mech, qs, qg, **query.options)
    fig, axs = plt.subplots(1, 2, figsize=(12, 5.4))
    plot_atlas(free, ("q2", "q3"), ax=axs[0], mech=mech, color_by="none",
               title=f"neglecting singularities: length {free.length:.2f}")
    plot_atlas(avoid, ("q2", "q3"), ax=axs[1], mech=mech,
               title=f"avoiding singularities (b_max = {query.options['b_max']:g}): length {avoid.length:.2f}")
    for ax in axs:
        ax.set_xlim(-6, 6)
        ax.set_ylim(-6, 4)
        ax.set_aspect("equal", adjustable="box")
    fig.suptitle("Fig. 8: the sinusoid of Sec. IV-A, projected on (q2, q3)")
    fig.tight_layout()
    fig.savefig(outdir / "fig8_sinusoid.png", dpi=110)
    plt.close(fig)
    if html:
        export_html(mech, avoid, outdir / "fig8_sinusoid.html", coords=("q2", "q3", "q1"))


def fig11(outdir: Path, html: bool = False) -> None:
    import matplotlib.pyplot as plt

    import sfplanner as sf
    from sfplanner import paper
    from sfplanner.viz import export_html, plot_atlas, plot_workspace
    from sfplanner.viz._common import atlas_b, robust_range

    query = paper.QUERIES["3rrr-fixed-orientation"]
    mech = query.load_mechanism()
    qs, qg = query.configurations(mech)
    opts = dict(query.options)
    res = sf.plan(mech, qs, qg, **opts)
    full = sf.build_atlas(mech, qs, time_limit=120, **opts)
    fig = plt.figure(figsize=(12.5, 5.6))
    ax = fig.add_subplot(1, 2, 1)
    plot_workspace(full, ("x", "y"), ax=ax, show_path=False)
    plot_atlas(res, ("x", "y"), ax=ax, color_by="domain", mech=mech, n_singular=1500,
               title=f"explored: {res.n_charts} charts; exhaustive atlas: {len(full.centers)} charts")
    ax.set_aspect("equal", adjustable="box")
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    names = full.coordinate_names
    C = np.asarray(full.centers)
    b = atlas_b(full)
    vmin, vmax = robust_range(b)
    sc = ax3.scatter(C[:, names.index("x")], C[:, names.index("y")], b, c=b, s=1.5, cmap="viridis",
                     vmin=vmin, vmax=vmax, depthshade=False)
    P = np.asarray(res.path)
    ax3.plot(P[:, res.names.index("x")], P[:, res.names.index("y")], res.b, color="#00a000", lw=2.5)
    ax3.set_xlabel("x")
    ax3.set_ylabel("y")
    ax3.set_zlabel("b")
    ax3.view_init(elev=28, azim=-60)
    fig.colorbar(sc, ax=ax3, shrink=0.7, label="b")
    ax3.set_title("chart centers of the exhaustive atlas over (x, y, b)")
    fig.suptitle("Fig. 11: the 3-RRR at theta = 0, from P_s = (0.4, -0.6) to P_g = (1.4, 1.5)")
    fig.tight_layout()
    fig.savefig(outdir / "fig11_3rrr.png", dpi=110)
    plt.close(fig)
    if html:
        export_html(mech, res, outdir / "fig11_3rrr.html", frame="platform", atlas=full, atlas_coords=("x", "y", "b"))


def fig12(outdir: Path, html: bool = False) -> None:
    import matplotlib.pyplot as plt

    import sfplanner as sf
    from sfplanner import paper
    from sfplanner.viz import export_html, plot_snapshots

    query = paper.QUERIES["3rrr-mode-change"]
    mech = query.load_mechanism()
    qs, qg = query.configurations(mech)
    res = sf.plan(mech, qs, qg, time_limit=300, **query.options)
    if res.status != "found":
        print(f"fig12: {res.status}: {res.message}", flush=True)
        return
    fig = plot_snapshots(mech, res, 9, frame="platform",
                         title=f"Fig. 12: 3-RRR, (+,-,-) at theta = 0 to (-,+,-) at theta = -pi/2 "
                               f"({res.n_charts} charts, {res.seconds:.0f} s)")
    fig.savefig(outdir / "fig12_3rrr_snapshots.png", dpi=100)
    plt.close(fig)
    if html:
        export_html(mech, res, outdir / "fig12_3rrr.html", frame="platform")


FIGURES = ("fig8", "fig11", "fig12")


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m sfplanner.viz.paper_figures",
        description="Re-draw the paper's Figs. 8, 11 and 12 with sfplanner (about two minutes).")
    parser.add_argument("outdir", nargs="?", default="sfplanner-figures",
                        help="folder for the figures, created when missing (default ./sfplanner-figures; "
                             "the repository's copies are in docs/figures)")
    parser.add_argument("--html", action="store_true", help="also write the animated standalone pages")
    parser.add_argument("--only", default=",".join(FIGURES),
                        help=f"comma-separated subset of {','.join(FIGURES)} (default: all)")
    args = parser.parse_args(argv)
    only = [f.strip() for f in args.only.split(",") if f.strip()]
    unknown = [f for f in only if f not in FIGURES]
    if unknown:
        parser.error(f"--only: unknown figure(s) {unknown}; choose from {list(FIGURES)}")
    import matplotlib

    matplotlib.use("Agg")
    outdir = Path(args.outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    for f in (fig8, fig11, fig12):
        if f.__name__ not in only:
            continue
        t = time.perf_counter()
        f(outdir, args.html)
        print(f"{f.__name__}: {time.perf_counter() - t:.1f} s -> {outdir}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
