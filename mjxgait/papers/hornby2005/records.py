"""The hornby2005 study folder as one flat record: what :mod:`.analysis` reads.

:func:`load_runs` reads every step's arrays of a study folder (``mjxgait study hornby2005``, :mod:`.study`) and
keys them as the earlier runs file did: the ``budget`` step's at the top level (device, seeds, budgets, key),
each experiment's as ``<short name>/<field>``, the Table VI step's as ``table6/<field>``, the batch comparison's
as ``batch1/`` and ``batchB/<field>`` (its own keys).
"""

from __future__ import annotations

import pathlib

from mjxgait.study import StepRun, load

__all__ = ["load_runs"]


def load_runs(folder) -> dict:
    """The study folder ``folder`` as the flat record of :mod:`.analysis`, in step order."""
    out = {}
    for name, r in load(pathlib.Path(folder)).items():
        if not isinstance(r, StepRun):
            raise ValueError(f"{folder}: {name} is an optimizer arm; the hornby2005 study folder holds steps only")
        prefix = "" if name in ("budget", "batch") else f"{name}/"
        out.update({prefix + k: v for k, v in r.arrays.items()})
    return out
