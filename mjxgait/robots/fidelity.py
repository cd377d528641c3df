"""Physics settings a robot can be simulated with (:func:`with_fidelity`)."""

from __future__ import annotations

import functools

from mjxgait.robots.edits import feet_only, option_edit, with_edits
from mjxgait.robots.model import Edit, Robot

#: Physics settings a robot can be simulated with (:func:`with_fidelity`).
FIDELITIES = ("shipped", "fast", "reference")


def fidelity_edit(robot: Robot, fidelity: str) -> Edit | None:
    """The :class:`Edit` of a physics setting of :data:`FIDELITIES` for ``robot`` (None for
    ``"shipped"``, which changes nothing); see :func:`with_fidelity`."""
    if fidelity not in FIDELITIES:
        raise ValueError(f"unknown fidelity {fidelity!r}; choose from {FIDELITIES}")
    if fidelity == "shipped":
        return None
    if fidelity == "reference":
        return option_edit("reference", iterations=30, ls_iterations=50, tolerance=1e-10)
    return Edit("fast", functools.partial(feet_only, frozenset(robot.foot_geoms)))


def with_fidelity(robot: Robot, fidelity: str) -> Robot:
    """The robot under another physics setting (a new model; the given one is not touched).

    * ``"shipped"`` — no edit: the robot as given (``robot`` itself is returned);
    * ``"fast"`` — only the foot geoms collide (the torso's and every other body's contacts with
      the floor are switched off): for walking gaits the forward speed is unchanged against the
      converged reference (``scripts/fidelity.py``) and MJX steps faster. Falls are still detected
      (they are read from the torso's height and tilt, not from contacts), but a gait that drags
      its body along the floor is no longer stopped by it;
    * ``"reference"`` — a converged solver: 30 Newton iterations, 50 line-search iterations,
      tolerance 1e-10 (the yardstick of the fidelity study; slow).

    The setting is an :class:`Edit` (:func:`fidelity_edit`) added to the robot's others
    (:func:`with_edits`): a surface or obstacles applied before or after are kept.
    """
    edit = fidelity_edit(robot, fidelity)
    return robot if edit is None else with_edits(robot, edit)


