"""Calibrate the niehaus2007 trial noise on the paper's own sets (issue 23, claim 3).

The paper re-ran its best sets 30 times on the real robot (Table III): sd / mean 0.086 at 0 deg and 0.158 at
90 deg. Here the Table II sets (0 and 90 deg) walk the acceleration walk 30 times at each servo-offset noise
level (offsets ~ N(0, sd) per joint and walk) and the table gives mean, sd, sd / mean, and the re-runs' mean /
max; the level whose sd / mean is nearest the paper's (mean over the two sets, in log) is
``mjxgait.papers.niehaus2007.NOISE_DEG``.

    python scripts/niehaus2007_noise.py [--reruns 30] [--levels 0.03,0.05,0.1,0.2,0.3,0.5,1] [--out FILE.npz]

Native MuJoCo on the CPU (one batched call per level; about a minute on 2 cores).
"""

from __future__ import annotations

import argparse

import jax
import numpy as np

from mjxgait import robots
from mjxgait.papers import niehaus2007 as nh
from mjxgait.papers.niehaus2007 import analysis

PAPER_CV = {0: 12.027 / 140.1, 90: 14.072 / 89.1}
"""Table III: sd / mean of the 30 re-runs of the 0 and 90 deg best sets on the real robot."""


def curve(levels, reruns: int = 30, key=None, backend: str = "native", duration: float = 20.0) -> dict:
    """``{(set, level): (reruns,) cm}`` for the Table II sets 0 and 90 deg (one batched rollout per level)."""
    sim_ = nh.walk_simulator(robots.load("kondo_khr1"), duration, backend)
    key = jax.random.PRNGKey(23) if key is None else key
    out = {}
    walks = np.concatenate([np.repeat(np.asarray(nh.walk_vector(nh.table2(d), float(d)))[None], reruns, 0)
                            for d in (0, 90)])
    for i, lv in enumerate(levels):
        f = np.asarray(nh.walk_evaluate(sim_, jax.random.fold_in(key, i), walks, float(lv)))
        out[(0, lv)], out[(90, lv)] = f[:reruns], f[reruns:]
    return out


def choose(levels, res: dict) -> float:
    """The level whose sd / mean is nearest the paper's (log distance, summed over the two sets)."""
    def miss(lv):
        cv = [analysis.cv(res[(d, lv)]) for d in (0, 90)]
        return sum(abs(np.log(max(c, 1e-6) / PAPER_CV[d])) for c, d in zip(cv, (0, 90)))
    return float(min(levels, key=miss))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reruns", type=int, default=30)
    ap.add_argument("--levels", default="0.03,0.05,0.1,0.2,0.3,0.5,1")
    ap.add_argument("--backend", default="native")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    levels = [float(v) for v in args.levels.split(",")]
    res = curve(levels, args.reruns, backend=args.backend)
    print(analysis.noise_markdown(levels, res, PAPER_CV))
    print(f"\nnearest the paper's scatter: {choose(levels, res)} deg")
    if args.out:
        np.savez(args.out, levels=np.array(levels), **{f"tab2_{d}_{lv:g}": v for (d, lv), v in res.items()})


if __name__ == "__main__":
    main()
