"""The hornby2005 claims (Hornby et al. 2005, §II-IV, and ours), fixed before the runs that decide them
(``../shared/STUDY_RULES.md`` rule 2; issue 37): what the paper says, the statistic, the test, the claimed
direction and margin, and the claimed effect for the power statement, in standard deviations of the seeds'
bests. The speed claims (1, 2 per surface, 3, 4) are judged on each seed's best **walked again alone**,
noise-free, beside the noisy fitness; claim 6 on falls by the torso rule. :mod:`.analysis` judges them
(:func:`mjxgait.study.judge`); claims 5 and 7-10 keep their earlier rules there.
"""

from __future__ import annotations

from mjxgait.study import Claim

__all__ = ["CLAIMS", "CLAIM_1", "CLAIM_2", "CLAIM_3", "CLAIM_4", "CLAIM_6", "PACE_WALKS_CHECK", "PAPER_POST_FILL",
           "SD_ERS_CM_MIN", "SD_OPENR_CM_MIN"]

SD_OPENR_CM_MIN = 100.0
"""The spread between seeds of an OPEN-R run's bests, assumed for the power statements before the re-run: the sd of
the stored bests walked alone, noise-free (``notebooks/hornby2005/``, 20 seeds: pace 105, trot 100 cm/min)."""
SD_ERS_CM_MIN = 75.0
"""The same for the ERS-110 runs (stored, 10 seeds each: regular 84, obstructed 64, seeded 72 cm/min)."""
PAPER_POST_FILL = {"openr-pace": 330, "openr-trot": 600}
"""§III: the evaluations each OPEN-R run evolved after its initial population stood (the pace reached 1020 cm/min
330 evaluations after its 84 draws; the trot ran about 600)."""
PACE_WALKS_CHECK = "pace_walks"
"""The world check of claims 1 and 4: the paper's own Table I pace walks in our model (:data:`.world.PACE_WALKS`)."""
TABLE6_GAIN = {"office_carpet": 213.0, "robocup_carpet": 229.0, "tatami": 207.0, "wood": 56.0}
"""Table VI: the obstructed-carpet gait's speed minus the regular-carpet gait's on each surface (cm/min)."""

CLAIM_1 = Claim(
    "1", "the evolved pace is faster than the evolved trot on the OPEN-R (§III: 1020 vs 650 cm/min)",
    "per seed: its best walked again alone, noise-free (cm/min after the switch), pace vs trot, both after the "
    "paper's post-fill evaluations", test="mann_whitney", effect=(1020.0 - 650.0) / SD_OPENR_CM_MIN,
    requires=(PACE_WALKS_CHECK,))
CLAIM_2 = tuple(
    Claim(f"2 ({s})", f"the gait evolved on the obstructed carpet is faster on {s} (§IV, Table VI: {g:+.0f} cm/min)",
          "per seed's best: mean noise-free forward speed over 3 robot variants x 3 trials on the surface, "
          "obstructed vs regular run", test="mann_whitney", effect=g / SD_ERS_CM_MIN)
    for s, g in TABLE6_GAIN.items())
"""Claim 2 ("more robust on every surface") as one claim per surface; it holds where all four hold, fails where
one fails (:func:`.analysis.claim2_overall`)."""
CLAIM_3 = Claim(
    "3", "the run seeded with the Table II gait does better still (§IV: 900 cm/min, the unseeded obstructed gait 600)",
    "per seed: its best walked again alone, noise-free, on the obstructed carpet (cm/min), seeded vs unseeded",
    test="mann_whitney", effect=(900.0 - 600.0) / SD_ERS_CM_MIN)
CLAIM_4 = Claim(
    "4", "the robot moves at over 10 m/min (abstract, §III: the pace, 1020 cm/min)",
    "per pace seed: its best walked again alone, noise-free, against 1000 cm/min, after the paper's post-fill "
    "evaluations", margin=1000.0, effect=(1020.0 - 1000.0) / SD_OPENR_CM_MIN, requires=(PACE_WALKS_CHECK,))
CLAIM_5 = Claim("5", "the evolved gaits beat the hand-built ones (crawl 500-600 cm/min)",
                "per seed: its best's re-walked speed against 600 cm/min, pace and trot (Wilcoxon)", margin=600.0)
CLAIM_6 = Claim(
    "6", "random pace draws fall more often (§II-D: 84 draws for 30 standing paces)",
    "per random initial draw walked once (a §II-C trial with eq. 1's dip): fell by the torso height/tilt rule, "
    "pace vs trot (Fisher exact, the odds ratio)", test="fisher")
CLAIMS = (
    CLAIM_1, *CLAIM_2, CLAIM_3, CLAIM_4, CLAIM_5, CLAIM_6,
    Claim("7", "the steps evolved on the obstructed carpet are higher (§IV)",
          "per seed's best: mean of front and rear swing height, obstructed vs regular", test="mann_whitney"),
    Claim("8", "the regular-carpet gaits are halfway between a crawl and a trot (§IV)",
          "regular-run bests in the crawl-trot box against the box's share under the initial draw", test="binomial"),
    Claim("9", "the evolved trot drags a third leg along the ground (§III)",
          "bests with a paw down in >= 90 % of the control steps, trot vs pace (Fisher exact)", test="fisher"),
    Claim("10", "batch B reaches the quality of the paper's batch 1 at equal evaluations (ours)",
          "per seed: the final best re-scored on 6 fresh trials, batch B - batch 1, within 10 % of batch 1's median",
          test="equivalence", alternative="two-sided", margin=0.1, source="ours"),
)
"""Every claim in the summary's order. Claims 1, 2, 3, 4 and 6 are judged by :func:`mjxgait.study.judge` on the
statistics above (issue 37); claims 5 and 7-10 by their earlier rules (:func:`.analysis.all_verdicts`)."""
