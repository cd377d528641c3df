"""The hornby2005 claims (Hornby et al. 2005, §II-IV, and ours), fixed before the runs that decide them
(``../shared/STUDY_RULES.md`` rule 2; issue 37): what the paper says, the statistic, the test, the claimed
direction and margin, and the claimed effect for the power statement, in standard deviations of the seeds'
bests. The speed claims (1, 2 per surface, 3, 4) are judged on each seed's best **walked again alone**,
noise-free, beside the noisy fitness; claim 6 on falls by the torso rule. Claims 5 and 7-10 were judged by hand-made
rules until issue 37's follow-up; they are declared here now (each margin's basis in its docstring; where the old rule
had a margin it is kept) and judged on the stored folder's re-walks where it has them (5: each best walked alone; 9:
each best's paw contacts in its re-walk; 10: each final best re-walked on 6 fresh trials). :mod:`.analysis` judges
every claim (:func:`mjxgait.study.judge`, :func:`mjxgait.study.not_testable`).
"""

from __future__ import annotations

from mjxgait.study import Claim

__all__ = ["BATCH_MARGIN_CM_MIN", "CLAIMS", "CLAIM_1", "CLAIM_2", "CLAIM_3", "CLAIM_4", "CLAIM_5", "CLAIM_6", "CLAIM_7",
           "CLAIM_8", "CLAIM_9", "CLAIM_10", "DRAG_CONTACT", "HAND_BUILT_CM_MIN", "HYBRID_FH", "HYBRID_LR", "HYBRID_PRIOR",
           "PACE_WALKS_CHECK", "PAPER_POST_FILL", "SD_ERS_CM_MIN", "SD_OPENR_CM_MIN"]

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
one fails (:func:`.analysis.overall`)."""
CLAIM_3 = Claim(
    "3", "the run seeded with the Table II gait does better still (§IV: 900 cm/min, the unseeded obstructed gait 600)",
    "per seed: its best walked again alone, noise-free, on the obstructed carpet (cm/min), seeded vs unseeded",
    test="mann_whitney", effect=(900.0 - 600.0) / SD_ERS_CM_MIN)
CLAIM_4 = Claim(
    "4", "the robot moves at over 10 m/min (abstract, §III: the pace, 1020 cm/min)",
    "per pace seed: its best walked again alone, noise-free, against 1000 cm/min, after the paper's post-fill "
    "evaluations", margin=1000.0, effect=(1020.0 - 1000.0) / SD_OPENR_CM_MIN, requires=(PACE_WALKS_CHECK,))
HAND_BUILT_CM_MIN = 600.0
"""§III: the best hand-built OPEN-R gait, the fast crawl of 6 m/min (the crawl 5 m/min); the evolved gaits beat it."""
CLAIM_5 = tuple(
    Claim(f"5 ({g})", f"the evolved {g} beats the hand-built gaits (§I, §III: the fast crawl 600 cm/min; the {g} {v:.0f})",
          f"per {g} seed: its best walked again alone, noise-free (cm/min after the switch), against 600 cm/min, after the "
          "paper's post-fill evaluations", margin=HAND_BUILT_CM_MIN, effect=(v - HAND_BUILT_CM_MIN) / SD_OPENR_CM_MIN,
          requires=(PACE_WALKS_CHECK,) if g == "pace" else ())
    for g, v in (("pace", 1020.0), ("trot", 650.0)))
"""Claim 5 ("the evolved gaits beat the hand-built ones") as one claim per gait (a claim of two parts is two claims):
Wilcoxon signed-rank of the re-walked bests against the fast crawl's 600 cm/min (the old rule's reference, kept), the
effect the paper's gait's excess over it (pace 1020, trot 650 cm/min) in :data:`SD_OPENR_CM_MIN`. The pace part needs
the pace world check (claims 1, 4); both need §III's evolution after the fill. It holds where both hold, fails where one
fails (:func:`.analysis.overall`)."""
CLAIM_6 = Claim(
    "6", "random pace draws fall more often (§II-D: 84 draws for 30 standing paces)",
    "per random initial draw walked once (a §II-C trial with eq. 1's dip): fell by the torso height/tilt rule, "
    "pace vs trot (Fisher exact, the odds ratio)", test="fisher")
CLAIM_7 = Claim(
    "7", "the steps evolved on the obstructed carpet are higher (§IV: \"individuals evolved steps high enough to move "
    "over the rods\", the regular carpet \"no such pressure to use high steps\")",
    "per seed's best: the mean of its front and rear swing heights (mm, Table II), obstructed vs regular run",
    test="mann_whitney", effect=1.0)
"""Claim 7: Mann-Whitney, obstructed > regular, margin 0 (the paper gives no size; the old rule's margin 0, kept); the
effect for the power statement is ours, 1 SD of the seeds' swing heights (a large effect: the paper's words describe a
difference visible in one run each)."""
HYBRID_LR, HYBRID_FH = (0.4, 0.6), (0.55, 0.70)
"""The crawl-trot box (L-R, F-H): L-R within 0.1 of the trot's and crawl's 0.5, F-H strictly between the trot's 0.5 and
the crawl's 0.75 (Table IV), the old rule's box, kept."""
HYBRID_PRIOR = 0.24
"""The box's share under the initial draw, uniform on Table II's initial ranges (L-R 0.25-0.5, F-H 0.5-0.75): 0.4 x 0.6
(:func:`.analysis.hybrid_share_prior` computes it from the ranges; the tests check the two agree)."""
CLAIM_8 = Claim(
    "8", "the gaits evolved on the regular carpet are halfway between a crawl and a trot (§IV)",
    "regular-run bests with (L-R, F-H) in the crawl-trot box (:data:`HYBRID_LR`, :data:`HYBRID_FH`): k of n against "
    "the box's share under the initial draw", test="binomial", margin=HYBRID_PRIOR)
"""Claim 8: exact binomial test of the share of regular-run bests in the box against :data:`HYBRID_PRIOR` (the old
rule's reference, kept): holds where evolution puts significantly more bests in the box than the initial draw does.
The old rule also asked for more than half; one claim has one margin, and the prior is the claim's null (the EA does
not prefer hybrids). No effect size is claimed: no power statement."""
DRAG_CONTACT = 0.9
"""A paw that touches the ground in this share of a walk's control steps or more is dragged (a trot's paw swings for
about a third of its cycle, so a lifted one touches at most ~0.7 of the steps; the old rule's threshold, kept)."""
CLAIM_9 = Claim(
    "9", "the evolved trot drags a third leg along the ground (§III, unlike the evolved pace)",
    "per trot seed's best walked again alone: whether a paw touched the ground in >= 90 % of the control steps; k of "
    "n against one half, after the paper's post-fill evaluations", test="binomial", margin=0.5)
"""Claim 9 on the trot alone: exact binomial test that most evolved trot bests drag (the old rule's "most", kept as the
margin 0.5). The old rule compared with the pace bests (Fisher); that contrast needs a pace that walks, which this
model lacks (:data:`PACE_WALKS_CHECK`), so the pace's share is reported beside. §III: early trots drag and evolution
reduces it, so it needs the paper's evolution after the fill (600 evaluations)."""
BATCH_MARGIN_CM_MIN = 55.0
"""Claim 10's equivalence margin: the old rule's 10 % of batch 1's median, fixed as a number from the stored folder
(batch 1's median re-scored fitness 552 cm/min; its median re-walked speed 567)."""
CLAIM_10 = Claim(
    "10", "batch B reaches the quality of the paper's batch 1 at equal evaluations (ours: §II-D's sequence vs our "
    "parallel steps, on the noisy fitness with re-evaluation)",
    "per seed: its final best's mean re-walked speed over 6 fresh trials (noise-free, each its own walk), batch B - "
    "batch 1, paired by seed (both arms draw from the same seed keys)", test="equivalence", alternative="two-sided",
    margin=BATCH_MARGIN_CM_MIN, effect=0.52, source="ours")
"""Claim 10: TOST equivalence of the paired differences (Wilcoxon) within +-:data:`BATCH_MARGIN_CM_MIN`; the effect for
the power statement is the margin in SDs of a difference of two independent seeds' bests: 55 / (sqrt 2 x
:data:`SD_ERS_CM_MIN`) = 0.52."""
CLAIMS = (CLAIM_1, *CLAIM_2, CLAIM_3, CLAIM_4, *CLAIM_5, CLAIM_6, CLAIM_7, CLAIM_8, CLAIM_9, CLAIM_10)
"""Every claim in the summary's order, each judged by :func:`mjxgait.study.judge` (:func:`.analysis.all_verdicts`)."""
