"""The exact-polytope A* against the dimension d (issue 15 item 3): charts, seconds, memory,
polytope vertices and faces per chart, and where the time goes, on d = 2..6.

    python -m benchmarks.highdim [--limit 60] [--only NAME ...] [--baseline COMMIT] [--no-profile] [--tracemalloc]
                                 [--weight W]

Each query is planned with ``planner="astar"`` in a fresh subprocess (its own peak memory,
``ru_maxrss``), with ``time_limit = --limit`` seconds; kernels are compiled first by an untimed
small run of the same query.  Per query: status, seconds (wall: ``time_limit`` is wall time) and CPU seconds of
the process (the machine is shared: compare those), charts, charts expanded, charts whose
polytope has its vertices (all of them when polytopes are exact everywhere), the median and largest
vertex and face counts per polytope (over the charts that have vertices), the median neighbour
count, peak RSS and its growth during the timed run (the vertex counts are read after it, on a sample of
charts), and (unless ``--no-profile``) the cProfile
totals of the functions that take the time: the compiled kernels show as single calls
(``_coordinate`` = the polytope and neighbour kernel of a new chart, ``project`` = Newton), the
profile adds a little Python overhead to every call.

Memory: the polytope store's vertex rows (allocated = the arrays' rows, top = rows ever handed out
since the last compaction, reserved/live = the rows the polytopes with vertices hold / use) and face
rows, the store's bytes, and the other per-chart arrays (centers, bases, neighbour lists), read at
the end of the run, and over time: the same counts and the current RSS at every growth of the store
(``memory_trace``: :data:`TRACE_KEPT` of them, evenly spread; the largest row counts over all of them
in ``v_rows_allocated_max``, ``f_rows_allocated_max``).  ``--tracemalloc`` also traces Python/NumPy
allocations during the timed run (slower: for where the memory goes, not for the seconds) and reports the peak and the largest
allocation sites.

``--baseline COMMIT`` runs the same measurement, in the same run, on the sources of another
commit (``git archive`` of its ``sfplanner/`` into a cache directory beside the results, compiled
there once): the "before" of a change against this worktree's "after".

Writes ``benchmarks/results/highdim.json``.
"""
from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .run import RESULTS, ROOT, machine

#: The queries, by d: the paper's (d = 2, 3) for the vertex counts, then the Gough-Stewart set.
QUERIES = ("sinusoid", "rrr_mode_change", "stewart_4dof", "stewart_5dof", "stewart_move", "stewart_rotate",
           "stewart_twist_nopath")
#: The functions whose profile totals are reported (matched on the function name).
PROFILED = ("_coordinate", "add_chart", "expand", "project", "query_radius", "astar", "_follow", "replay_cuts",
            "_outside_direction", "outside_direction", "plan")


#: Charts whose polytopes are read (after the timed run) for the vertex and face counts.
SAMPLE = 40


def _stats(atlas) -> dict:
    """Counts of an atlas after the timed run: charts expanded, with vertices (lazy polytopes have
    none until asked), neighbours; vertices and faces per polytope over :data:`SAMPLE` charts evenly
    spread over the atlas (reading a lazy one computes its vertices: untimed, after the run)."""
    charts = atlas.charts
    has = sum(bool(getattr(c.polytope, "has_vertices", lambda: True)()) for c in charts)
    out = {"d": int(atlas.manifold.d), "expanded": int(atlas.n_expanded), "with_vertices": has,
           "neighbors_median": float(np.median([len(c.neighbors) for c in charts])) if charts else 0.0}
    sample = [charts[i].polytope for i in np.unique(np.linspace(0, len(charts) - 1, SAMPLE).astype(int))]
    if sample:
        nv = [p.n_vertices() for p in sample]
        nf = [p.n_faces for p in sample]
        out.update(vertices_median=float(np.median(nv)), vertices_max=int(max(nv)),
                   faces_median=float(np.median(nf)), faces_max=int(max(nf)), sampled=len(sample))
    return out


def _rss_mb() -> float:
    """The current resident set size of this process, MB (Linux /proc; NaN elsewhere)."""
    try:
        return int(Path("/proc/self/statm").read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20
    except (OSError, ValueError, IndexError):
        return float("nan")


def store_memory(store) -> dict:
    """Rows and bytes of a :class:`sfplanner.atlas.polytope.PolytopeStore` (read from its arrays only,
    so that a baseline commit's store reads the same way): vertex rows allocated (the arrays' length),
    ``top`` (the first never-used row: rows handed out, dead ones included), reserved and live (the
    blocks of the polytopes with vertices: their capacity and their vertex count), the same for face
    rows, the mask words per vertex row, and the bytes of the vertex, face and per-polytope arrays."""
    S = store.arrays
    n = int(store.count)
    has = S.lazy[:n] == 0
    vbytes = S.V.nbytes + S.M.nbytes + S.N2.nbytes
    fbytes = S.FN.nbytes + S.Fo.nbytes + S.Fown.nbytes
    pbytes = sum(getattr(S, k).nbytes for k in ("vs", "vn", "vc", "maxn2", "fs", "fn", "fc", "lazy"))
    return {"polytopes": n, "with_vertices": int(has.sum()),
            "v_rows_allocated": int(S.V.shape[0]), "v_rows_top": int(S.tops[0]),
            "v_rows_reserved": int(S.vc[:n][has].sum()), "v_rows_live": int(S.vn[:n][has].sum()),
            "f_rows_allocated": int(S.Fo.shape[0]), "f_rows_top": int(S.tops[1]),
            "f_rows_reserved": int(S.fc[:n].sum()), "f_rows_live": int(S.fn[:n].sum()),
            "mask_words": int(S.M.shape[1]), "vertex_mb": vbytes / 2 ** 20, "face_mb": fbytes / 2 ** 20,
            "polytope_mb": pbytes / 2 ** 20}


def atlas_memory(atlas) -> dict:
    """The store's counts (:func:`store_memory`) and the atlas's other per-chart memory, MB: the
    contiguous centers and bases (``_C``, ``_B``: allocated by doubling), each chart's own center and
    basis arrays, and the neighbour lists (list objects and the distinct int objects beyond the
    small-int cache)."""
    charts = atlas.charts
    own = sum(c.center.nbytes + c.basis.nbytes for c in charts)
    nb = sum(len(c.neighbors) for c in charts)
    lists = sum(sys.getsizeof(c.neighbors) for c in charts)
    big = len({id(k) for c in charts for k in c.neighbors if k > 256})  # the int objects (shared or not)
    out = store_memory(atlas.polytopes)
    out.update(centers_bases_mb=(atlas._C.nbytes + atlas._B.nbytes) / 2 ** 20, chart_arrays_mb=own / 2 ** 20,
               neighbor_entries=nb, neighbors_mb=(lists + 28 * big) / 2 ** 20)
    return out


#: Growth events of the store kept in a row's ``memory_trace`` (evenly spread, the last one included).
TRACE_KEPT = 40


def _thinned(trace: list, k: int) -> list:
    """At most k entries of trace, evenly spread over it, its last one included."""
    if len(trace) <= k:
        return trace
    return [trace[i] for i in np.unique(np.linspace(0, len(trace) - 1, k).astype(int))]


def _trace_store(trace: list, t0: float):
    """Wrap PolytopeStore.grow (the class's) to append the store's counts and the RSS after every
    growth to ``trace``; returns the original, to put back."""
    from sfplanner.atlas import polytope

    orig = polytope.PolytopeStore.grow

    def grow(self, code):
        orig(self, code)
        m = store_memory(self)
        trace.append({"t": time.perf_counter() - t0, "rss_mb": _rss_mb(),
                      **{k: m[k] for k in ("v_rows_allocated", "v_rows_top", "v_rows_live", "f_rows_allocated",
                                           "mask_words", "vertex_mb", "face_mb")}})

    polytope.PolytopeStore.grow = grow
    return orig


def one(name: str, limit: float, profile: bool, trace_malloc: bool = False, weight: float = 1.0) -> dict:
    """A* on one query in this process (call it in a fresh one): the row of the table."""
    import sfplanner as sf

    from . import problems

    q = problems.get([name])[0]
    kw = q.plan_kwargs()
    # compile every kernel A* uses, untimed: a small budget on the same query
    sf.plan(q.make_mechanism(), q.q_start, q.q_goal, **kw, max_charts=40)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    prof = cProfile.Profile() if profile else None
    trace: list = []
    if trace_malloc:
        import tracemalloc

        tracemalloc.start()
    t0, c0 = time.perf_counter(), time.process_time()
    orig = _trace_store(trace, t0)
    if prof is not None:
        prof.enable()
    try:
        res = sf.plan(q.make_mechanism(), q.q_start, q.q_goal, **kw, time_limit=limit, heuristic_weight=weight)
    finally:
        if prof is not None:
            prof.disable()
        from sfplanner.atlas import polytope

        polytope.PolytopeStore.grow = orig
    sec, cpu = time.perf_counter() - t0, time.process_time() - c0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    rss_end = _rss_mb()
    malloc = None
    if trace_malloc:
        import tracemalloc

        snap = tracemalloc.take_snapshot()
        cur, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        top = snap.statistics("lineno")[:8]
        malloc = {"current_mb": cur / 2 ** 20, "peak_mb": peak / 2 ** 20,
                  "top": [{"where": str(s.traceback[0]), "mb": s.size / 2 ** 20, "count": s.count} for s in top]}
    row = {"query": name, "heuristic_weight": weight, "status": res.status, "seconds": sec, "cpu_seconds": cpu,
           "charts": int(res.n_charts),
           "length": float(res.length) if res.found else None, "maxrss_mb": rss / 1024,
           "maxrss_growth_mb": (rss - rss0) / 1024, "rss_end_mb": rss_end, "message": res.message,
           "v_rows_allocated_max": max([t["v_rows_allocated"] for t in trace], default=0),
           "f_rows_allocated_max": max([t["f_rows_allocated"] for t in trace], default=0),
           "memory_trace": _thinned(trace, TRACE_KEPT)}
    if malloc is not None:
        row["tracemalloc"] = malloc
    if res.atlas is not None and len(res.atlas):
        row["memory"] = atlas_memory(res.atlas)  # before _stats reads (materializes) its sample
        row.update(_stats(res.atlas))
        row["us_per_chart"] = 1e6 * sec / len(res.atlas)
    if prof is not None:
        st = pstats.Stats(prof).stats  # {(file, line, func): (cc, nc, tt, ct, callers)}
        kern: dict = {}
        for (_, _, func), (_, nc, tt, ct, _) in st.items():
            if func in PROFILED:
                k = kern.setdefault(func, {"calls": 0, "tottime": 0.0, "cumtime": 0.0})
                k["calls"] += nc
                k["tottime"] += tt
                k["cumtime"] = max(k["cumtime"], ct)
        row["profile"] = kern
    return row


def _subprocess(name: str, limit: float, profile: bool, src: Path, trace_malloc: bool = False,
                weight: float = 1.0) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(src), str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["SFPLANNER_JIT"] = "compile"
    cmd = [sys.executable, "-m", "benchmarks.highdim", "--one", name, "--limit", str(limit), "--weight", str(weight)]
    if not profile:
        cmd.append("--no-profile")
    if trace_malloc:
        cmd.append("--tracemalloc")
    # cwd = src: ``python -m`` puts it first on sys.path, so that sfplanner comes from there
    p = subprocess.run(cmd, cwd=src, env=env, capture_output=True, text=True, timeout=limit + 900)
    for line in reversed(p.stdout.splitlines()):
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    return {"query": name, "status": "crashed", "stderr": p.stderr[-2000:]}


def _baseline_sources(commit: str) -> Path:
    """A directory holding ``sfplanner/`` as of ``commit`` (kept, so that its numba cache stays)."""
    full = subprocess.run(["git", "rev-parse", commit], cwd=ROOT, capture_output=True, text=True,
                          check=True).stdout.strip()
    dest = Path(tempfile.gettempdir()) / f"sfplanner-baseline-{full[:12]}"
    if not (dest / "sfplanner" / "__init__.py").exists():
        dest.mkdir(parents=True, exist_ok=True)
        arch = subprocess.run(["git", "archive", full, "sfplanner"], cwd=ROOT, capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(dest)], input=arch, check=True)
    return dest


def _line(tag: str, r: dict) -> str:
    return (f"[{tag}] {r['query']} d={r.get('d')}: {r['status']} {r.get('seconds', float('nan')):.2f} s "
            f"({r.get('cpu_seconds', float('nan')):.2f} s CPU), "
            f"{r.get('charts')} charts ({r.get('expanded')} expanded, {r.get('with_vertices')} with vertices), "
            f"vertices {r.get('vertices_median')} / {r.get('vertices_max')}, faces {r.get('faces_median')}, "
            f"rss {r.get('maxrss_mb', float('nan')):.0f} MB (+{r.get('maxrss_growth_mb', float('nan')):.0f})"
            + (f"; {_memory_cell(r)}" if r.get("memory") else ""))


def _memory_cell(r: dict) -> str:
    """The store's vertex rows (allocated / top / live) and MB, at the end of the run."""
    m = r["memory"]
    return (f"{m['v_rows_allocated']} / {m['v_rows_top']} / {m['v_rows_live']} "
            f"({m['vertex_mb']:.0f} + {m['face_mb']:.0f} MB)")


def _cell(r: dict | None) -> str:
    if not r:
        return "- | - | - | - | -"
    if r.get("status") == "crashed":
        return "crashed | - | - | - | -"
    v = f"{r.get('vertices_median', 0):.0f} / {r.get('vertices_max', '-')}" if "vertices_median" in r else "-"
    charts = f"{r.get('charts')}"
    if r.get("with_vertices") is not None and r.get("with_vertices") != r.get("charts"):
        charts += f" ({r['with_vertices']} with vertices)"
    return (f"{r['status']} | {r['seconds']:.3g} ({r.get('cpu_seconds', float('nan')):.3g}) | {charts} | {v} | "
            f"{r.get('maxrss_mb', float('nan')):.0f} (+{r.get('maxrss_growth_mb', float('nan')):.0f})")


def _weight_note(meta: dict) -> str:
    w = meta.get("weight", 1.0) or 1.0
    return f", `heuristic_weight = {w:g}`" if w != 1.0 else ""


#: What "before" was in the first highdim.json (a run's ``--baseline-note`` says it since).
FIRST_BASELINE_NOTE = "eager exact polytopes, the double-loop edge search"


def section(data: dict, title: str = "The exact-polytope A* against the dimension d (`python -m benchmarks.highdim`)"
            ) -> list[str]:
    """The docs/benchmarks.md section of a highdim.json (``python -m benchmarks.report`` adds it)."""
    meta = data["meta"]
    m = meta["machine"]
    rows = data["rows"]
    before = {r["query"]: r for r in rows.get("before", [])}
    after = {r["query"]: r for r in rows.get("after", [])}
    L = [f"## {title}", "",
         f"`{meta['command']}`, {m['date_utc']}, load average at start "
         f"{', '.join(f'{v:.1f}' for v in m.get('load_average_at_start', []))} on {m['cores']} cores, commit "
         f"`{m.get('git_commit')}`{' (with uncommitted changes)' if m.get('git_dirty') else ''}. A* "
         f"(`planner=\"astar\"`{_weight_note(meta)}) with `time_limit = {meta['limit']:g}` s (wall), each in a fresh "
         "process after an "
         "untimed compile run. *seconds*: wall (CPU of the process in parentheses: the machine is shared, compare "
         "those); *charts*: in the atlas (how many have their vertices at the end: lazy polytopes, d >= 4, get "
         "them only when asked, and drop them once closed); *vertices*: per polytope, median / max over "
         f"{SAMPLE} charts spread over the atlas, read after the run; *RSS*: peak resident MB of the process (its growth "
         "during the A*)." + (f" **before** = commit `{meta['baseline']}` ({meta.get('baseline_note') or FIRST_BASELINE_NOTE}), "
                              "run in the same run on the same machine." if meta.get("baseline") else ""),
         ""]
    head = "status | s (CPU s) | charts | vertices | RSS MB"
    if before:
        L += [f"| query | d | before: {head.replace(' | ', ' | before: ')} | after: {head.replace(' | ', ' | after: ')} |",
              "|---|---|" + "---|" * 10]
    else:
        L += [f"| query | d | {head} |", "|---|---|" + "---|" * 5]
    for name, r in after.items():
        d = r.get("d", before.get(name, {}).get("d", "-"))
        L.append(f"| {name} | {d} | " + (f"{_cell(before.get(name))} | " if before else "") + f"{_cell(r)} |")
    L.append("")
    mem = [(n, before.get(n), r) for n, r in after.items() if r.get("memory")]
    if mem:
        L += ["The polytope store at the end of the run: vertex rows allocated / handed out (dead ones included) / "
              "live (the vertices of the polytopes that have them), their MB (vertex arrays + face arrays), and the "
              "largest vertex-row count over the run (at every growth of the store):", "",
              "| query | " + ("before: rows alloc / top / live (MB) | before: max alloc | " if before else "")
              + "rows alloc / top / live (MB) | max alloc |", "|---|" + "---|" * (4 if before else 2)]
        for n, b, r in mem:
            cells = [(_memory_cell(x) if x and x.get("memory") else "-",
                      x.get("v_rows_allocated_max") or x["memory"]["v_rows_allocated"]
                      if x and x.get("memory") else "-") for x in ([b] if before else []) + [r]]
            L.append(f"| {n} | " + " | ".join(f"{c} | {m}" for c, m in cells) + " |")
        L.append("")
    prof = [(n, r["profile"]) for n, r in after.items() if r.get("profile")]
    if prof:
        L += ["Where the time goes after (cProfile of the timed run, tottime s; the compiled kernels are single "
              "calls: `_coordinate` = a new chart's polytope and neighbour kernel, `replay_cuts` = a lazy "
              "polytope's materialization, `project` = Newton):", "",
              "| query | _coordinate | replay_cuts | project | query_radius | astar |", "|---|---|---|---|---|---|"]
        for n, pr in prof:
            cell = lambda k: f"{pr[k]['tottime']:.3g} ({pr[k]['calls']})" if k in pr else "-"  # noqa: E731
            L.append(f"| {n} | {cell('_coordinate')} | {cell('replay_cuts')} | {cell('project')} | "
                     f"{cell('query_radius')} | {cell('astar')} |")
        L.append("")
    return L


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.highdim", description=__doc__.splitlines()[0])
    ap.add_argument("--limit", type=float, default=60.0, help="A*'s time_limit per query, seconds")
    ap.add_argument("--only", nargs="+", help="query names (default: %s)" % ", ".join(QUERIES))
    ap.add_argument("--baseline", help="also measure the sources of this commit (the 'before')")
    ap.add_argument("--baseline-note", help="what the baseline commit is (for the page)")
    ap.add_argument("--no-profile", action="store_true")
    ap.add_argument("--weight", type=float, default=1.0, help="A*'s heuristic_weight (1: the paper's A*)")
    ap.add_argument("--tracemalloc", action="store_true", help="trace Python/NumPy allocations (slower)")
    ap.add_argument("--out", default=str(RESULTS / "highdim.json"))
    ap.add_argument("--one", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        row = one(args.one, args.limit, not args.no_profile, args.tracemalloc, args.weight)
        sys.stdout.write("\nRESULT " + json.dumps(row, default=float) + "\n")
        return 0
    names = args.only or list(QUERIES)
    runs = {"after": ROOT}
    if args.baseline:
        runs = {"before": _baseline_sources(args.baseline), "after": ROOT}
    out: dict = {"meta": {"machine": machine(), "limit": args.limit, "weight": args.weight, "baseline": args.baseline,
                          "baseline_note": args.baseline_note,
                          "command": "python -m benchmarks.highdim " + " ".join(argv or sys.argv[1:])},
                 "rows": {}}
    for name in names:  # before and after of each query next to each other: the same machine load
        for tag, src in runs.items():
            r = _subprocess(name, args.limit, not args.no_profile, src, args.tracemalloc, args.weight)
            out["rows"].setdefault(tag, []).append(r)
            print(_line(tag, r), flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
