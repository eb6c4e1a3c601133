"""Parameter sweeps: one :func:`sfplanner.plan` per case, run in parallel (``sf.sweep``).

A robot designer's question, "for each design (link lengths, clearance ``b_max``, actuation) and
each pair of configurations: is there a singularity-free path, how long, how close to a
singularity?", is a list of cases, each a mechanism's parameters, a start, a goal and
:func:`~sfplanner.plan` keywords.  :func:`sweep` runs each case in a worker (the mechanism is made
there by ``make_mechanism(**params)``; a worker keeps the mechanisms it made for the cases that
follow) and returns a :class:`SweepResult`: one row per case, in the order of the cases.

Schedulers (``scheduler=``): ``"dask"`` (dask's local process scheduler, ``dask.compute`` of
``dask.delayed`` tasks; or a ``distributed.Client`` passed as the scheduler), ``"processes"``
(:class:`concurrent.futures.ProcessPoolExecutor`, no dask), ``"sequential"`` (in this process) and
``"auto"``.  The process schedulers start their workers with ``spawn`` (a fresh interpreter, as
dask does: no fork of a process that may hold threads), with ``OMP_NUM_THREADS`` /
``OPENBLAS_NUM_THREADS`` / ``MKL_NUM_THREADS`` = 1 (many workers each with a multithreaded BLAS
only compete for the cores).  Each worker imports sfplanner and loads the compiled kernels from
numba's on-disk cache (:mod:`sfplanner._jit`); that start-up is the main cost of a small sweep
(docs/api.md, "Parameter sweeps", gives the measured numbers).

Determinism: the randomized planners' seed of case ``i`` is :func:`case_seed` ``(seed, i)`` (unless
the case gives its own ``seed``), so the same cases and seed give the same rows with any
scheduler and any number of workers, except where a case's ``time_limit`` decides the answer.
"""
from __future__ import annotations

import contextlib
import hashlib
import inspect
import itertools
import json
import math
import os
import pickle
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence

import numpy as np

from ._atomic import atomic_output
from .codes import Status
from .errors import QueryError, SfPlannerError, preview
from .options import AtlasOptions, QueryOptions

SCHEDULERS = ("auto", "dask", "processes", "sequential")
#: Environment of the worker processes: one BLAS/OpenMP thread each.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: Mechanisms a worker process keeps (by maker and parameters) for the cases that follow.
MECHANISM_CACHE = 8
#: The keys of a case besides the :func:`sfplanner.plan` keywords.
CASE_KEYS = ("params", "q_start", "q_goal", "label")
#: The :func:`sfplanner.plan` keywords that a case cannot give (the sweep sets them).
_NOT_CASE = ("mech", "q_start", "q_goal", "progress")
#: The numeric columns of a :class:`SweepResult` (name, dtype).
COLUMNS = (("status", np.int8), ("length", float), ("n_charts", np.int64), ("seconds", float),
           ("cpu_seconds", float), ("compile_seconds", float), ("mechanism_seconds", float), ("max_abs_b", float),
           ("min_abs_det", float), ("n_points", np.int64), ("seed", np.int64))


def plan_keywords() -> tuple[str, ...]:
    """The keywords of :func:`sfplanner.plan` that a case may give (``b_max``, ``r``, ``planner``, ...)."""
    from .planner import plan

    return tuple(n for n in inspect.signature(plan).parameters if n not in _NOT_CASE)


def case_seed(seed: int, index: int) -> int:
    """The seed of case ``index`` (an int in [0, 2**32)) from the sweep's ``seed``: a function of both only
    (numpy's SeedSequence), so the rows do not depend on the scheduler or the order the cases ran in."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1, dtype=np.uint32)[0])


# -- cases ---------------------------------------------------------------------------------------
def sweep_grid(params: Mapping[str, Sequence[Any]] | None = None,
               queries: Sequence[Any] = (), **options: Any) -> list[dict[str, Any]]:
    """The cases of a full grid: every combination of the ``params`` values (each a list), of the
    ``queries`` (``(q_start, q_goal)`` pairs, or dicts with ``q_start``, ``q_goal`` and optional
    ``label``) and of the option values (each keyword of :func:`sfplanner.plan`: a list of values,
    or one value for all).  The order: params (the first name slowest), then queries, then options
    in the order given.  E.g. ``sweep_grid(params={"l2": [1.2, 1.35]}, queries=[(qs, qg)],
    b_max=[3.333, 5])`` is four cases."""
    params = dict(params or {})
    for name, values in params.items():
        if not isinstance(values, (list, tuple)) or not values:
            raise QueryError(f"sweep_grid: params[{name!r}] must be a non-empty list of values, got {preview(values)}")
    if isinstance(queries, (str, bytes)) or not isinstance(queries, Sequence) or not queries:
        raise QueryError(f"sweep_grid: queries must be a non-empty list of (q_start, q_goal) pairs, got {preview(queries)}")
    known = plan_keywords()
    opts: dict[str, list[Any]] = {}
    for name, values in options.items():
        if name not in known:
            raise QueryError(f"sweep_grid: unknown option {name!r}; known: {list(known)}")
        opts[name] = list(values) if isinstance(values, (list, tuple)) else [values]
        if not opts[name]:
            raise QueryError(f"sweep_grid: option {name!r} has no values")
    qs = [_query_entry(q, i) for i, q in enumerate(queries)]
    cases = []
    for pvals in itertools.product(*params.values()):
        for q in qs:
            for ovals in itertools.product(*opts.values()):
                cases.append({"params": dict(zip(params, pvals)), **q, **dict(zip(opts, ovals))})
    return cases


def _query_entry(q: Any, i: int) -> dict[str, Any]:
    if isinstance(q, Mapping):
        extra = sorted(set(q) - {"q_start", "q_goal", "label"})
        if extra or "q_start" not in q or "q_goal" not in q:
            raise QueryError(f"sweep_grid: queries[{i}] must have q_start and q_goal (and optionally label), "
                             f"got the keys {sorted(q)}")
        return dict(q)
    if isinstance(q, (list, tuple)) and len(q) == 2:
        return {"q_start": q[0], "q_goal": q[1]}
    raise QueryError(f"sweep_grid: queries[{i}] must be a (q_start, q_goal) pair, got {preview(q)}")


def _check_cases(cases: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The cases as plain dicts (q_start/q_goal as float lists), each key checked: a QueryError names
    the case and the key."""
    if isinstance(cases, Mapping) or isinstance(cases, (str, bytes)):
        raise QueryError("sweep: cases must be an iterable of dicts (one per case), e.g. from sf.sweep_grid")
    known = plan_keywords()
    out = []
    for i, case in enumerate(cases):
        if not isinstance(case, Mapping):
            raise QueryError(f"sweep: case {i} must be a dict with q_start, q_goal (and params, plan keywords), "
                             f"got {type(case).__name__}")
        for k in case:
            if k not in CASE_KEYS and k not in known:
                raise QueryError(f"sweep: case {i}: unknown key {preview(k)}; known: {list(CASE_KEYS) + list(known)}")
        for k in ("q_start", "q_goal"):
            if k not in case:
                raise QueryError(f"sweep: case {i} has no {k}")
        c = dict(case)
        params = c.get("params") or {}
        if not isinstance(params, Mapping) or not all(isinstance(k, str) for k in params):
            raise QueryError(f"sweep: case {i}: params must be a dict of keyword arguments of make_mechanism, "
                             f"got {preview(params)}")
        c["params"] = dict(params)
        for k in ("q_start", "q_goal"):
            try:
                c[k] = [float(v) for v in np.asarray(c[k], dtype=float).reshape(-1)]
            except (TypeError, ValueError):
                raise QueryError(f"sweep: case {i}: {k} must be a sequence of numbers, got {preview(c[k])}") from None
        out.append(c)
    if not out:
        raise QueryError("sweep: no cases")
    return out


# -- the mechanism in the worker -------------------------------------------------------------------
def _maker_blob(make_mechanism: Any) -> bytes:
    """``make_mechanism`` pickled for a worker process: a YAML path as such, a callable by cloudpickle
    (lambdas, closures; installed with dask) or else pickle (module-level functions)."""
    if isinstance(make_mechanism, (str, os.PathLike)):
        return pickle.dumps(("yaml", str(Path(make_mechanism).expanduser().resolve())))
    try:
        import cloudpickle

        return cloudpickle.dumps(("callable", make_mechanism))
    except ImportError:
        pass
    try:
        return pickle.dumps(("callable", make_mechanism))
    except Exception as exc:  # noqa: BLE001 - pickle raises several kinds
        raise QueryError(f"sweep: make_mechanism {preview(make_mechanism)} cannot be sent to a worker process "
                         f"({type(exc).__name__}: {exc}); a lambda or closure needs cloudpickle "
                         "(pip install 'sfplanner[sweep]'), else use a module-level function or "
                         "scheduler='sequential'") from None


def _check_maker(make_mechanism: Any, cases: list[dict[str, Any]]) -> None:
    if isinstance(make_mechanism, (str, os.PathLike)):
        with_params = [i for i, c in enumerate(cases) if c["params"]]
        if with_params:
            i = with_params[0]
            raise QueryError(f"sweep: case {i} gives params {preview(cases[i]['params'])}, but make_mechanism is the "
                             f"YAML file {str(make_mechanism)!r}, which takes none; vary the mechanism with a "
                             "function make_mechanism(**params)")
        return
    if not callable(make_mechanism):
        raise QueryError(f"sweep: make_mechanism must be a function make_mechanism(**params) or a YAML file path, "
                         f"got {preview(make_mechanism)}")


def _make(kind: str, what: Any, params: Mapping[str, Any]) -> Any:
    if kind == "yaml":
        from .mechanism.pinocchio_model import load_mechanism

        return load_mechanism(what)
    try:
        return what(**params)
    except SfPlannerError:
        raise
    except Exception as exc:  # the user's own function: its failure is this case's error
        raise QueryError(f"make_mechanism(**{preview(dict(params))}) raised {type(exc).__name__}: {exc}") from exc


class _Mechanisms:
    """The mechanisms made in this process, by (maker, params): at most MECHANISM_CACHE."""

    def __init__(self) -> None:
        self.made: dict[tuple[str, str], Any] = {}

    def get(self, key: str, blob: bytes | None, maker: Any, params: Mapping[str, Any]) -> Any:
        k = (key, repr(sorted(params.items())))
        if k in self.made:
            return self.made[k]
        if maker is None:
            assert blob is not None
            try:
                maker = pickle.loads(blob)
            except Exception as exc:  # noqa: BLE001 - e.g. the function's module is not importable here
                raise QueryError(f"make_mechanism could not be loaded in the worker process ({type(exc).__name__}: "
                                 f"{exc}); give a function of an importable module, or scheduler='sequential'") from exc
        kind, what = maker if isinstance(maker, tuple) else ("callable", maker)
        mech = _make(kind, what, params)
        if len(self.made) >= MECHANISM_CACHE:
            self.made.pop(next(iter(self.made)))
        self.made[k] = mech
        return mech


_WORKER_MECHANISMS = _Mechanisms()


def _row(index: int, case: Mapping[str, Any], seed: int, get_mech: Callable[[Mapping[str, Any]], Any],
         options: AtlasOptions | None, query: QueryOptions | None) -> dict[str, Any]:
    """Run one case: its row (a dict of the :data:`COLUMNS`, ``message``, ``index``)."""
    from .planner import plan

    kw = {k: v for k, v in case.items() if k not in CASE_KEYS}
    kw.setdefault("seed", seed)
    row: dict[str, Any] = {"index": index, "seed": int(kw["seed"]), "length": math.nan, "n_charts": 0,
                           "seconds": 0.0, "cpu_seconds": 0.0, "compile_seconds": 0.0, "mechanism_seconds": 0.0,
                           "max_abs_b": math.nan, "min_abs_det": math.nan, "n_points": 0}
    t0 = time.perf_counter()
    try:
        mech = get_mech(case["params"])
    except SfPlannerError as exc:
        row.update(status=int(Status.ERROR), message=f"{type(exc).__name__}: {exc}",
                   mechanism_seconds=time.perf_counter() - t0)
        return row
    row["mechanism_seconds"] = time.perf_counter() - t0
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        res = plan(mech, case["q_start"], case["q_goal"], options, query, **kw)
    except SfPlannerError as exc:
        row.update(status=int(Status.ERROR), message=f"{type(exc).__name__}: {exc}", seconds=time.perf_counter() - t0,
                   cpu_seconds=time.process_time() - c0)
        return row
    row["cpu_seconds"] = time.process_time() - c0
    b = np.abs(np.asarray(res.b, dtype=float))
    max_b = float(b.max()) if res.found and b.size and np.isfinite(b).all() else math.nan
    row.update(status=int(Status[res.status.upper()]), message=res.message, length=float(res.length),
               n_charts=int(res.n_charts), seconds=float(res.seconds), compile_seconds=float(res.compile_seconds),
               max_abs_b=max_b, min_abs_det=1.0 / max_b if math.isfinite(max_b) else math.nan,
               n_points=int(len(res.path)))
    return row


def _worker(task: tuple) -> dict[str, Any]:
    """A case in a worker process: ``task = (index, case, seed, maker_key, maker_blob, options, query)``."""
    index, case, seed, key, blob, options, query = task
    row = _row(index, case, seed, lambda p: _WORKER_MECHANISMS.get(key, blob, None, p), options, query)
    row["pid"] = os.getpid()
    return row


@contextlib.contextmanager
def _worker_environment() -> Iterator[None]:
    """:data:`WORKER_ENV` in os.environ while worker processes start (a spawned process inherits it),
    restored afterwards."""
    old = {k: os.environ.get(k) for k in WORKER_ENV}
    os.environ.update(WORKER_ENV)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


# -- the result --------------------------------------------------------------------------------------
@dataclass
class SweepResult:
    """The rows of a sweep, one per case, in the order of the cases.

    Attributes
    ----------
    cases:
        The cases (dicts: ``params``, ``q_start``, ``q_goal`` as lists, the plan keywords, ``label``).
    status:
        (n,) int8 codes of :class:`sfplanner.codes.Status` (0 found, 1 no_path, 2 budget_exhausted,
        3 inconclusive, 4 error: the mechanism or the query raised an sfplanner error, see
        :attr:`messages`); :attr:`status_names` the names.
    length:
        (n,) x-space length of the path (:attr:`sfplanner.PlanResult.length`), NaN without one.
    n_charts, n_points:
        (n,) charts in the atlas (0 for an error), points of the path.
    seconds, cpu_seconds, compile_seconds, mechanism_seconds:
        (n,) wall time of the query in its worker (:attr:`sfplanner.PlanResult.seconds`; up to the error for
        a refused query), the worker's CPU time for it (compiling included: wall >> CPU means the worker
        waited for a core), its kernel compile time apart, and the time make_mechanism took for the case
        (0 when the worker had made that mechanism already: a worker keeps its last MECHANISM_CACHE).
    max_abs_b, min_abs_det:
        (n,) max |b| along a found path (b = 1/det(Phi_y), eq. 6; at most b_max) and min |det(Phi_y)|
        = 1 / max |b|: how close the path comes to a forward singularity.  NaN without a path.
    seed:
        (n,) the seed each case ran with (used by the randomized planners only).
    messages:
        The planner's sentence on each case (or the error).
    scheduler, workers, wall_seconds:
        How it ran: the scheduler used, the worker processes (1 in process) and the sweep's wall time.
    """

    cases: list[dict[str, Any]]
    status: np.ndarray
    length: np.ndarray
    n_charts: np.ndarray
    seconds: np.ndarray
    cpu_seconds: np.ndarray
    compile_seconds: np.ndarray
    mechanism_seconds: np.ndarray
    max_abs_b: np.ndarray
    min_abs_det: np.ndarray
    n_points: np.ndarray
    seed: np.ndarray
    messages: list[str]
    scheduler: str = "sequential"
    workers: int = 1
    wall_seconds: float = 0.0
    pids: list[int] = field(default_factory=list)

    @classmethod
    def from_rows(cls, cases: list[dict[str, Any]], rows: list[dict[str, Any]], **how: Any) -> "SweepResult":
        cols: dict[str, Any] = {name: np.array([r[name] for r in rows], dtype=dt) for name, dt in COLUMNS}
        return cls(cases=cases, messages=[str(r["message"]) for r in rows],
                   pids=[int(r.get("pid", os.getpid())) for r in rows], **cols, **how)

    def __len__(self) -> int:
        return len(self.cases)

    @property
    def status_names(self) -> list[str]:
        """The status of each case by name ("found", "no_path", "budget_exhausted", "inconclusive", "error")."""
        return [Status(int(s)).name.lower() for s in self.status]

    def counts(self) -> dict[str, int]:
        """How many cases ended with each status (every status, 0 included)."""
        names = self.status_names
        return {s.name.lower(): names.count(s.name.lower()) for s in Status}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the cases, one row per case, how it ran (NaN as None)."""
        def num(v: Any) -> Any:
            v = v.item() if isinstance(v, np.generic) else v
            return None if isinstance(v, float) and not math.isfinite(v) else v

        rows = []
        for i in range(len(self)):
            row = {name: num(getattr(self, name)[i]) for name, _ in COLUMNS}
            row["status"] = self.status_names[i]
            row["message"] = self.messages[i]
            rows.append(row)
        return {"format": "sfplanner-sweep", "version": 1, "cases": [_jsonable(c) for c in self.cases], "rows": rows,
                "counts": self.counts(), "scheduler": self.scheduler, "workers": int(self.workers),
                "wall_seconds": float(self.wall_seconds)}

    def save(self, path: str | os.PathLike) -> None:
        """Write :meth:`to_dict` as JSON, atomically (:mod:`sfplanner._atomic`)."""
        text = json.dumps(self.to_dict(), indent=1)
        with atomic_output(path, "w", encoding="utf-8") as fh:
            fh.write(text)

    def table(self, columns: Sequence[str] | None = None) -> str:
        """A text table, one line per case: its parameters and options, then status, length, charts,
        max |b|, seconds."""
        varied = _varied(self.cases)
        head = varied + ["status", "length", "charts", "max|b|", "seconds"]
        lines = []
        for i, c in enumerate(self.cases):
            vals = [_short(_lookup(c, k)) for k in varied]
            vals += [self.status_names[i], _fmt(self.length[i]), str(int(self.n_charts[i])), _fmt(self.max_abs_b[i]),
                     f"{self.seconds[i]:.3f}"]
            lines.append(vals)
        widths = [max(len(h), *(len(r[j]) for r in lines)) for j, h in enumerate(head)]
        out = ["  ".join(h.ljust(w) for h, w in zip(head, widths))]
        out += ["  ".join(v.ljust(w) for v, w in zip(r, widths)) for r in lines]
        return "\n".join(out)


def _jsonable(v: Any) -> Any:
    if isinstance(v, Mapping):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return _jsonable(v.tolist())
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    return repr(v)


def _lookup(case: Mapping[str, Any], key: str) -> Any:
    return case["params"].get(key.split(".", 1)[1]) if key.startswith("params.") else case.get(key)


def _varied(cases: list[dict[str, Any]]) -> list[str]:
    """The keys whose values differ between cases (params as ``params.NAME``), in first-seen order."""
    keys: list[str] = []
    for c in cases:
        for k in [f"params.{p}" for p in c["params"]] + [k for k in c if k != "params"]:
            if k not in keys:
                keys.append(k)
    varied = [k for k in keys if len({repr(_lookup(c, k)) for c in cases}) > 1]
    if "label" in varied:  # the label names the query
        varied = [k for k in varied if k not in ("q_start", "q_goal")]
    return varied


def _short(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, str):
        return v if len(v) <= 30 else v[:27] + "..."
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list) and all(isinstance(x, float) for x in v):
        return "[" + ",".join(f"{x:.3g}" for x in v) + "]"
    return preview(v, 30)


def _fmt(v: float) -> str:
    return f"{v:.4g}" if math.isfinite(v) else "-"


# -- the sweep -------------------------------------------------------------------------------------
def have_dask() -> bool:
    """Whether dask is importable (``pip install 'sfplanner[sweep]'``)."""
    try:
        import dask  # noqa: F401
    except ImportError:
        return False
    return True


def sweep(make_mechanism: Any, cases: Iterable[Mapping[str, Any]], *, options: AtlasOptions | None = None,
          query: QueryOptions | None = None, scheduler: Any = "auto", workers: int | None = None, seed: int = 0,
          progress: Callable[[dict[str, Any]], None] | None = None) -> SweepResult:
    """Run :func:`sfplanner.plan` on every case, in parallel; a :class:`SweepResult` (rows in the
    order of the cases).

    ``make_mechanism``: a function ``make_mechanism(**case["params"])`` returning a mechanism, called
    in the worker (a module-level function, or a lambda / closure: the process schedulers send it
    with cloudpickle, which comes with dask), or the path of a mechanism YAML file (loaded with
    :func:`sfplanner.load_mechanism`; its cases take no params).  ``cases``: dicts with ``q_start``,
    ``q_goal``, optional ``params`` and ``label``, and any keyword of :func:`sfplanner.plan`
    (``b_max``, ``r``, ``planner``, ``max_charts``, ``time_limit``, ...: budgets are per case);
    :func:`sweep_grid` makes a grid of them.  ``options`` / ``query`` are the options objects of
    :func:`sfplanner.plan`, for every case (a case's keywords override their fields).

    A case whose mechanism or query raises an sfplanner error (or whose make_mechanism raises) is a
    row with status "error" and the message; the sweep goes on.  ``scheduler``: "auto" (dask when
    installed, else "processes"; "sequential" for a single case), "dask", "processes",
    "sequential", or a ``distributed.Client``.  ``workers``: processes (default ``os.cpu_count()``,
    never more than the cases).  ``seed``: case i runs with ``seed=case_seed(seed, i)`` unless it gives
    its own.  ``progress``, if given, is called in this process after each case with
    ``{"done", "total", "index", "status", "seconds"}`` (seconds since the sweep started).
    """
    t0 = time.perf_counter()
    _not_while_a_worker_starts()
    cases = _check_cases(cases)
    _check_maker(make_mechanism, cases)
    if options is not None and not isinstance(options, AtlasOptions):
        raise QueryError(f"sweep: options must be an sf.AtlasOptions, got {type(options).__name__}")
    if query is not None and not isinstance(query, QueryOptions):
        raise QueryError(f"sweep: query must be an sf.QueryOptions, got {type(query).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise QueryError(f"sweep: seed must be an integer >= 0, got {preview(seed)}")
    n = len(cases)
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise QueryError(f"sweep: workers must be an integer >= 1, got {preview(workers)}")
    workers = int(min(workers, n))
    client = None
    if not isinstance(scheduler, str):
        if not hasattr(scheduler, "get") or not hasattr(scheduler, "submit"):
            raise QueryError(f"sweep: scheduler must be one of {list(SCHEDULERS)} or a distributed.Client, "
                             f"got {preview(scheduler)}")
        client, scheduler = scheduler, "dask"
    if scheduler not in SCHEDULERS:
        raise QueryError(f"sweep: scheduler must be one of {list(SCHEDULERS)} (or a distributed.Client), "
                         f"got {preview(scheduler)}")
    if scheduler == "auto":
        scheduler = "sequential" if n == 1 else ("dask" if have_dask() else "processes")
    if scheduler == "dask" and not have_dask():
        raise ImportError("sweep: scheduler='dask' needs dask, which is not installed: pip install 'sfplanner[sweep]' "
                          "(or use scheduler='processes')")
    seeds = [case_seed(int(seed), i) for i in range(n)]
    done = [0]

    def report(row: dict[str, Any]) -> None:
        done[0] += 1
        if progress is not None:
            progress({"done": done[0], "total": n, "index": row["index"],
                      "status": Status(row["status"]).name.lower(), "seconds": time.perf_counter() - t0})

    rows: list[dict[str, Any]]
    if scheduler == "sequential":
        local = _Mechanisms()
        rows = []
        for i, c in enumerate(cases):
            rows.append(_row(i, c, seeds[i], lambda p: local.get("local", None, make_mechanism, p), options, query))
            report(rows[-1])
        workers = 1
    else:
        blob = _maker_blob(make_mechanism)
        key = hashlib.sha1(blob).hexdigest()
        tasks = [(i, c, seeds[i], key, blob, options, query) for i, c in enumerate(cases)]
        from concurrent.futures.process import BrokenProcessPool

        try:
            with _worker_environment():
                rows = (_run_dask(tasks, workers, client, report) if scheduler == "dask"
                        else _run_processes(tasks, workers, report))
        except BrokenProcessPool:
            raise SfPlannerError(f"sweep: a worker process of the {scheduler!r} scheduler died before it answered "
                                 f"(stderr says why). From a script, start the sweep under "
                                 "'if __name__ == \"__main__\":' (each worker imports the script: without it, "
                                 "the import starts the sweep again); a worker killed for memory dies so too") from None
        rows.sort(key=lambda r: r["index"])
        if client is not None:
            info: Any = client.scheduler_info() if hasattr(client, "scheduler_info") else {}
            workers = len(info.get("workers", {})) or workers
    return SweepResult.from_rows(cases, rows, scheduler=scheduler, workers=workers,
                                 wall_seconds=time.perf_counter() - t0)


def _not_while_a_worker_starts() -> None:
    """A worker process (spawn) runs the main script as ``__mp_main__`` while it starts (multiprocessing
    marks it ``_inheriting``): a sweep started there is a script without the ``if __name__ == "__main__":``
    guard.  One line instead of multiprocessing's traceback."""
    import multiprocessing

    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise SystemExit("sfplanner: error: sf.sweep was called while a worker process imported the main script: "
                         "start the sweep under 'if __name__ == \"__main__\":'")


def _run_processes(tasks: list[tuple], workers: int, report: Callable[[dict[str, Any]], None]) -> list[dict[str, Any]]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    rows = []
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(_worker, t) for t in tasks]
        try:
            for fut in as_completed(futures):
                rows.append(fut.result())
                report(rows[-1])
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise
    return rows


def _run_dask(tasks: list[tuple], workers: int, client: Any, report: Callable[[dict[str, Any]], None]
              ) -> list[dict[str, Any]]:
    import dask
    from dask.callbacks import Callback

    delayed = [dask.delayed(_worker, pure=False)(t, dask_key_name=f"sfplanner-case-{t[0]}") for t in tasks]
    if client is not None:
        return list(dask.compute(*delayed, scheduler=client))

    def posttask(key, result, dsk, state, worker_id):  # noqa: ANN001 - dask's callback signature
        if isinstance(result, dict) and "index" in result:
            report(result)

    with dask.config.set({"multiprocessing.context": "spawn"}), Callback(posttask=posttask):
        # chunksize 1: dask batches 6 tasks per submission by default, so a sweep of fewer than 12
        # cases would run in one worker
        return list(dask.compute(*delayed, scheduler="processes", num_workers=workers, chunksize=1))


# -- the sweep file of ``sfplanner sweep`` ------------------------------------------------------------
#: The keys of a sweep file (docs/cli.md, "sfplanner sweep").
SPEC_KEYS = ("mechanism", "params", "queries", "grid", "options", "seed")
QUERY_KEYS = ("start", "goal", "label", "paper")
#: Built-in mechanisms a sweep file can name: sinusoid (sfplanner.paper.sinusoid, params sigma and omega),
#: 3rrr (the shipped urdf/3rrr.yaml, as the demos), 3rrr-paper (eq. 13 written directly:
#: sfplanner.mechanism.threerrr.paper_mechanism).
BUILTIN_MECHANISMS = ("sinusoid", "3rrr", "3rrr-paper")


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep file: run it with ``sf.sweep(spec.make_mechanism, spec.cases, seed=spec.seed)``."""

    source: Path
    make_mechanism: Any  # a function or a YAML path
    cases: list[dict[str, Any]]
    seed: int = 0


def _spec_error(source: Path, fieldname: str, message: str, fix: str) -> QueryError:
    from .mechanism.spec import error

    return QueryError(str(error(source, fieldname, message, fix)))


def _builtin(name: str) -> Any:
    if name == "sinusoid":
        from .paper import sinusoid

        return sinusoid
    if name == "3rrr-paper":
        from .mechanism.threerrr import paper_mechanism

        return paper_mechanism
    from .demos import shipped

    return shipped("3rrr.yaml")


def read_spec(path: str | os.PathLike) -> SweepSpec:
    """Read and check a sweep file (YAML, see docs/cli.md): every error names the file, the field and
    what was expected (a QueryError; a missing file a FileNotFoundError).  The mechanism is made once
    here to check the queries (a partial configuration given as a mapping is completed with
    ``mech.complete``; a ``paper:`` query is the configuration of the paper's query of that name,
    its options the defaults of its cases)."""
    from ._yaml import YamlLimitError, read_yaml
    from .mechanism.spec import closest

    source = Path(path).expanduser().resolve()
    if not source.is_file():
        raise FileNotFoundError(f"sweep file {str(path)!r} does not exist")
    try:
        data = read_yaml(source)
    except OSError as exc:
        raise QueryError(f"{source}: cannot read the file ({exc.strerror or exc})") from None
    except YamlLimitError as exc:
        raise _spec_error(source, "<document>", str(exc), "correct the YAML") from None
    if not isinstance(data, Mapping):
        raise _spec_error(source, "<document>", f"expected a mapping at the top level, got {type(data).__name__}",
                          "start with 'mechanism: sinusoid' (or a mechanism YAML file) and 'queries: [...]'")
    for k in data:
        if k not in SPEC_KEYS:
            raise _spec_error(source, str(k), f"unknown key {preview(k)}", f"use only {list(SPEC_KEYS)} "
                              f"({closest(str(k), SPEC_KEYS)})")
    # the mechanism
    name = data.get("mechanism")
    if not isinstance(name, str) or not name.strip():
        raise _spec_error(source, "mechanism", f"expected a mechanism YAML file or one of {list(BUILTIN_MECHANISMS)}, "
                          f"got {preview(name)}", "write e.g. 'mechanism: sinusoid' or 'mechanism: ../urdf/3rrr.yaml'")
    if name in BUILTIN_MECHANISMS:
        maker = _builtin(name)
    else:
        p = Path(name).expanduser()
        p = p if p.is_absolute() else source.parent / p
        if not p.is_file():
            raise _spec_error(source, "mechanism", f"{name!r} is no built-in mechanism ({list(BUILTIN_MECHANISMS)}) "
                              f"and no file {str(p)!r} exists", "give a mechanism YAML file relative to this sweep file")
        maker = p.resolve()
    # params
    params: Any = data.get("params") or {}
    if not isinstance(params, Mapping):
        raise _spec_error(source, "params", f"expected a mapping name -> list of values, got {type(params).__name__}",
                          "write e.g. params: {sigma: [0.5, 0.6]}")
    if params and not callable(maker):
        raise _spec_error(source, "params", f"the mechanism {name!r} is a YAML file and takes no parameters",
                          "leave params out (vary b_max, r, ... under grid:), or use a built-in sinusoid")
    if params:
        known = tuple(inspect.signature(maker).parameters)
        for k, values in params.items():
            if k not in known:
                raise _spec_error(source, f"params.{k}", f"{name} has no parameter {preview(k)}",
                                  f"use {list(known)} ({closest(str(k), known)})")
            vals = values if isinstance(values, list) else [values]
            for j, v in enumerate(vals):
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise _spec_error(source, f"params.{k}[{j}]", f"expected a finite number, got {preview(v)}",
                                      "write a plain number")
    grid: dict[str, list[Any]] = {}
    plan_kw = plan_keywords()
    for section in ("options", "grid"):
        block = data.get(section) or {}
        if not isinstance(block, Mapping):
            raise _spec_error(source, section, f"expected a mapping option -> value{'s' if section == 'grid' else ''}, "
                              f"got {type(block).__name__}", f"write e.g. {section}: {{b_max: [3.333, 5], r: 0.2}}")
        for k, v in block.items():
            if k not in plan_kw:
                raise _spec_error(source, f"{section}.{k}", f"unknown option {preview(k)}",
                                  f"use options of sf.plan ({closest(str(k), plan_kw)})")
            if k in grid:
                raise _spec_error(source, f"{section}.{k}", f"{k} is given under both options and grid",
                                  "give it once")
            vals = v if section == "grid" and isinstance(v, list) else [v]
            if not vals:
                raise _spec_error(source, f"{section}.{k}", "an empty list", "give at least one value")
            grid[str(k)] = vals
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _spec_error(source, "seed", f"expected an integer >= 0, got {preview(seed)}", "write e.g. seed: 0")
    # the queries (configurations need the mechanism)
    queries = data.get("queries")
    if not isinstance(queries, list) or not queries:
        raise _spec_error(source, "queries", f"expected a non-empty list of queries, got {preview(queries)}",
                          "write e.g. queries: [{start: [0, 4.33, -0.38], goal: [0, -4.33, -0.38]}] "
                          "or queries: [{paper: sinusoid}]")
    cases = []
    for pvals in itertools.product(*[(v if isinstance(v, list) else [v]) for v in params.values()]):
        design = dict(zip(params, pvals))
        try:  # the configurations of each design: a partial one is completed on that design's mechanism
            mech = _make("yaml", maker, {}) if not callable(maker) else _make("callable", maker, design)
        except SfPlannerError as exc:
            raise _spec_error(source, "params" if design else "mechanism", f"the mechanism {name!r}"
                              f"{' with ' + preview(design) if design else ''} cannot be made: {exc}",
                              "correct the mechanism (or its parameters)") from None
        for q in [_spec_query(source, f"queries[{i}]", q, mech) for i, q in enumerate(queries)]:
            for ovals in itertools.product(*grid.values()):
                case = {"params": design, **q["defaults"], **dict(zip(grid, ovals)),
                        "q_start": q["q_start"], "q_goal": q["q_goal"]}
                if q.get("label"):
                    case["label"] = q["label"]
                cases.append(case)
    return SweepSpec(source=source, make_mechanism=maker if callable(maker) else str(maker), cases=cases, seed=seed)


def _spec_query(source: Path, where: str, q: Any, mech: Any) -> dict[str, Any]:
    """One entry of ``queries``: ``{q_start, q_goal, label, defaults}``."""
    from .mechanism.spec import closest
    from .paper import QUERIES

    if not isinstance(q, Mapping):
        raise _spec_error(source, where, f"expected a mapping with start and goal (or paper), got {preview(q)}",
                          "write e.g. {start: [0, 4.33, -0.38], goal: [0, -4.33, -0.38]}")
    for k in q:
        if k not in QUERY_KEYS:
            raise _spec_error(source, f"{where}.{k}", f"unknown key {preview(k)}", f"use {list(QUERY_KEYS)}")
    label = q.get("label")
    if label is not None and not isinstance(label, str):
        raise _spec_error(source, f"{where}.label", f"expected a text, got {preview(label)}", "write a short name")
    if "paper" in q:
        name = q["paper"]
        if ("start" in q) or ("goal" in q):
            raise _spec_error(source, where, "give either paper or start and goal", "leave one out")
        if name not in QUERIES:
            raise _spec_error(source, f"{where}.paper", f"unknown paper query {preview(name)}",
                              f"use one of {list(QUERIES)} ({closest(str(name), list(QUERIES))})")
        try:
            qs, qg = QUERIES[name].configurations(mech)
        except SfPlannerError as exc:
            raise _spec_error(source, f"{where}.paper", f"the query {name} does not fit this mechanism: {exc}",
                              f"use the mechanism {QUERIES[name].mechanism!r} with it") from None
        return {"q_start": qs.tolist(), "q_goal": qg.tolist(), "label": label or name,
                "defaults": dict(QUERIES[name].options)}
    out: dict[str, Any] = {"label": label, "defaults": {}}
    for k in ("start", "goal"):
        if k not in q:
            raise _spec_error(source, where, f"no {k}", "give start and goal (lists of numbers or name: value maps)")
        out[f"q_{k}"] = _spec_configuration(source, f"{where}.{k}", q[k], mech)
    return out


def _spec_configuration(source: Path, where: str, value: Any, mech: Any) -> list[float]:
    """A configuration: a list of nq numbers, or a mapping coordinate name -> number (a partial one
    completed with ``mech.complete``)."""
    names = list(mech.names)
    if isinstance(value, list):
        if len(value) != len(names):
            raise _spec_error(source, where, f"{len(value)} values, expected {len(names)} ({names})",
                              "give one number per coordinate, or a mapping name: value")
        vals = value
    elif isinstance(value, Mapping):
        vals = list(value.values())
        for k in value:
            if k not in names:
                raise _spec_error(source, f"{where}.{k}", f"unknown coordinate {preview(k)}", f"use {names}")
    else:
        raise _spec_error(source, where, f"expected a list of numbers or a mapping name: value, got {preview(value)}",
                          "write e.g. [0, 4.33, -0.38]")
    for j, v in enumerate(vals):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise _spec_error(source, f"{where}[{j}]", f"expected a finite number, got {preview(v)}", "write a plain number")
    if isinstance(value, list):
        return [float(v) for v in value]
    if len(value) == len(names):
        return [float(value[n]) for n in names]
    if not hasattr(mech, "complete"):
        raise _spec_error(source, where, f"missing coordinate(s) {[n for n in names if n not in value]}, and this "
                          "mechanism cannot complete a partial configuration", "give every coordinate")
    try:
        return [float(v) for v in mech.complete(fixed={str(k): float(v) for k, v in value.items()})]
    except SfPlannerError as exc:
        raise _spec_error(source, where, f"cannot complete it: {exc}", "give a configuration that closes the loops") from None
