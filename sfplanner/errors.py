"""Exception hierarchy of sfplanner.

Every error the library raises on purpose derives from :class:`SfPlannerError`.
Errors caused by the caller's input are also ``ValueError`` so that generic code
that catches ``ValueError`` keeps working.
"""
from __future__ import annotations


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
