"""The rong2009 studies: figures of the paper drawn from our runs."""

from __future__ import annotations

import numpy as np

from mjxgait import viz
from mjxgait.papers.rong2009.experiment import INERTIA


def plot_schedules(ax=None, k_max: int = 30):
    """Fig. 2: the inertia weight w(k) of eq. 7 and eq. 8 for k = 0 ... k_max."""
    ax = viz.axes(ax)
    k = np.arange(int(k_max) + 1)
    ax.plot(k, np.asarray(INERTIA["eq7"](k)), "o-", ms=3, color="tab:green", label="eq. 7")
    ax.plot(k, np.asarray(INERTIA["eq8"](k)), "s-", ms=3, color="tab:blue", label="eq. 8")
    ax.set_xlabel("iteration k")
    ax.set_ylabel("inertia weight w")
    ax.set_xlim(0, k_max)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    return ax
