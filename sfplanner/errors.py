"""Exception hierarchy of sfplanner.

Every error the library raises on purpose derives from :class:`SfPlannerError`.
Errors caused by the caller's input are also ``ValueError`` so that generic code
that catches ``ValueError`` keeps working.
"""
from __future__ import annotations

import reprlib
from typing import Any


class SfPlannerError(Exception):
    """Base class of all sfplanner errors."""


class MechanismError(SfPlannerError, ValueError):
    """A mechanism definition is invalid (bad Phi, bounds, actuation, URDF or YAML)."""


class QueryError(SfPlannerError, ValueError):
    """A planning query or an option is invalid (start, goal, r, b_max, ...)."""


class NumericalError(SfPlannerError, FloatingPointError):
    """A user function returned NaN/inf or a numerical method broke down."""


class InternalError(SfPlannerError, RuntimeError):
    """The planner broke its own contract (e.g. a path it was about to return as found failed the
    planner's final check): a bug in sfplanner, never a property of the query.  Please report it
    with the query that raised it."""


# -- bounded messages --------------------------------------------------------------------------
PREVIEW_CHARS = 80
_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = _REPR.maxfrozenset = 6
_REPR.maxstring = 60
_REPR.maxother = 60
_REPR.maxlong = 40


def preview(value: Any, limit: int = PREVIEW_CHARS) -> str:
    """A ``repr`` of ``value`` of at most ``limit`` characters, doing bounded work however large
    (or alias-shared) the value is: at most 6 items per collection, 3 levels deep."""
    try:
        text = _REPR.repr(value)
    except Exception:  # noqa: BLE001 - a broken __repr__: say what it is
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."
