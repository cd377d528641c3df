"""The kawai throw world the identification chose (``identified.json`` beside this module, written by
``scripts/identify_kawai.py``) and the ball-hand contact it sets: what :func:`.experiment.experiment`
reads for ``world="identified"`` (kept apart from :mod:`.identify`, which reads the analysis)."""

from __future__ import annotations

import functools
import json
import pathlib

from mjxgait import robots

#: the hand spheres' sliding friction on the ball (the ball-hand contact; estimate: rubber-tipped
#: plastic hands on a felt ball, 0.3-1.5; the shipped model has 1.0)
HAND_FRICTION_BOUNDS = (0.3, 1.5)
HAND_FRICTION_AS_BUILT = 1.0

RESULT_FILE = "identified.json"  # beside this module, written by scripts/identify_kawai.py


def identified_world() -> dict:
    """The identified constants (``identified.json``: :data:`.gait.WORLD_FIELDS` and ``hand_friction``)."""
    path = pathlib.Path(__file__).with_name(RESULT_FILE)
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing: run scripts/identify_kawai.py")
    result = json.loads(path.read_text())
    if "constants" not in result:
        raise ValueError(f"{path} has no identified constants (phase 'confirm' of scripts/identify_kawai.py has not run)")
    return result["constants"]


def _set_hand_friction(friction: float, spec) -> None:
    for name in ("l_hand", "r_hand"):
        g = spec.geom(name)
        g.friction = [friction, g.friction[1], g.friction[2]]


def with_hand_friction(robot, friction: float):
    """``robot`` with the hand spheres' sliding friction on the ball set to ``friction`` (a robot edit)."""
    if not HAND_FRICTION_BOUNDS[0] <= friction <= HAND_FRICTION_BOUNDS[1]:
        raise ValueError(f"kawai hand friction {friction!r} is outside {HAND_FRICTION_BOUNDS}")
    return robots.with_edits(robot, robots.Edit(f"hands{friction:.3f}", functools.partial(_set_hand_friction, float(friction))))
