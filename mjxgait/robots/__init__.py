"""Robot models: the MJCF files in ``models/`` and what the rest of mjxgait needs to know about them.

Every quadruped follows one convention (Rong et al. (2009) sec. 3, Fig. 1 and eq. 5; Hornby et al. (2005)
sec. II.A):

* legs in the order :data:`LEGS` = ``("rf", "lf", "rh", "lh")`` (right fore, left fore, right hind,
  left hind), everywhere;
* per leg three hinge joints, outer to inner: ``{leg}_rotator`` (pitch), ``{leg}_abductor`` (roll),
  ``{leg}_knee`` (pitch), driven by twelve position actuators of the same names, in the order
  ``rf_rotator, rf_abductor, rf_knee, lf_rotator, ..., lh_knee``;
* torso body ``torso`` with the free joint ``root``; a sphere geom ``{leg}_paw`` at each paw, a site
  ``{leg}_paw`` at the paw-sphere centre and a site ``{leg}_hip`` at the rotator-joint origin;
* SI units (m, rad, kg, s).

Canonical leg frame (the frame in which :mod:`mjxgait.kinematics` implements Rong et al. (2009) eq. 5):
origin at the rotator joint, ``x_c = sign_x * x_torso``, ``y_c = sign_y * y_torso``, ``z_c = z_torso`` (up), with
``sign_x = +1`` for fore and ``-1`` for hind legs and ``sign_y = +1`` for left and ``-1`` for right
legs. At zero joint angles the leg hangs straight down; positive rotator swings the paw towards
``+x_c``, positive abductor swings it outward, positive knee swings the lower limb towards ``+x_c``::

    x_c = l2 cos t1 sin t3 + l2 sin t1 cos t2 cos t3 + l1 sin t1 cos t2
    y_c = l1 sin t2 + l2 sin t2 cos t3
    z_c = l2 sin t1 sin t3 - l2 cos t1 cos t2 cos t3 - l1 cos t1 cos t2

Joint ranges in the files are therefore the same for all four legs (the hind-leg mirroring of the
Aibo's own joint convention is absorbed by ``sign_x``). ``tests/test_robots.py`` checks the model
against this formula numerically.

Everything here is derived from the MjModel (one source of truth): limb lengths from the body and site
positions, signs from the joint axes, limits from the joint ranges, the home pose from the ``home``
keyframe, the control period from the ``control_period`` custom numeric. Servo gains and torque
limits live only in the MJCF files; see ``models/README.md`` for the numbers and their sources.

Variants compose. A robot is its MJCF file plus an ordered tuple of :class:`Edit` s, each a named
function that changes a ``mujoco.MjSpec`` in place; :attr:`Robot.edits` records them and
:attr:`Robot.name` is derived from them (``"aibo_ers7+fast+wood"``). :func:`with_edits` appends edits:
it parses the file into a fresh spec, re-applies *all* the edits in order and compiles, so a second
variant of an already-varied robot keeps the first one (a physics setting of :func:`with_fidelity`,
a surface or obstacles of :mod:`mjxgait.terrain`, an :func:`option_edit`, any user :class:`Edit`)::

    r = with_fidelity(load("aibo_ers7"), "fast")
    r = mjxgait.terrain.on_surface(r, "wood")   # r.name == "aibo_ers7+fast+wood", torso still off
    r.spec()                                    # the file with both edits, compiles to r.model

A robot of one's own: :func:`from_mjcf` takes any MJCF (a file, an XML string or a
``mujoco.MjSpec``) and finds what the conventions above would have named: the trunk (the body with
the free joint), the feet (leaf bodies of the trunk's subtree that touch the floor when the robot
stands) and the legs (:class:`LegChain`: the actuated joints on the chain from the trunk to each
foot); a standing pose from a ``home`` keyframe or found by letting the robot settle under its
servos; and it adds what a rollout reads (a contact sensor per foot, the ``home`` keyframe, the
``control_period``) and converts options MJX cannot simulate, with a :class:`MjcfWarning` naming
each. These additions are the robot's *base* edits, replayed before its :attr:`Robot.edits` on every
rebuild, so :func:`with_edits`, :func:`with_fidelity` and :mod:`mjxgait.terrain` work on it as on a
shipped model (an XML string or spec is kept in memory, never re-read from a file).
"""

from __future__ import annotations

from mjxgait.kinematics import LEGS
from mjxgait.robots import discover, edits, fidelity, model
from mjxgait.robots.discover import DEFAULT_CONTROL_PERIOD, SETTLE_SECONDS, from_mjcf, load
from mjxgait.robots.edits import option_edit, with_edits
from mjxgait.robots.fidelity import FIDELITIES, fidelity_edit, with_fidelity
from mjxgait.robots.model import (JOINTS_PER_LEG, Edit, LegChain, LegGeometry, MjcfWarning, Robot, available, describe,
                                  from_model, models_dir)

__all__ = ["DEFAULT_CONTROL_PERIOD", "FIDELITIES", "JOINTS_PER_LEG", "LEGS", "Edit", "LegChain", "LegGeometry", "MjcfWarning", "Robot",
           "SETTLE_SECONDS", "available", "describe", "discover", "edits", "fidelity", "fidelity_edit", "from_mjcf", "from_model", "load", "model", "models_dir",
           "option_edit", "with_edits", "with_fidelity"]
