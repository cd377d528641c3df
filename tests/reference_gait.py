"""A fixed optimised rong2009 trot shared by the gait and simulator tests (a helper module, not a test file)."""

# The best rong2009 gait of scripts/servo_sensitivity.py (nominal servo, eq. 8, 4 seeds x 30
# iterations, PRNGKey(0); rounded to 3 decimals), RONG2009_NAMES order: fore/hind height 113.5 /
# 122.5 mm (hip 9 mm higher than the shoulder), stride 136 / 128 mm, period 0.154 s.
REFERENCE_GAIT = [113.513, 122.487, 36.043, 23.188, -27.432, 4.903, 19.21, 40.0, 27.525, 136.498,
                  128.404, 0.248, 0.15, 0.323, 0.311, 0.4, 0.133]
REFERENCE_SPEED_CM_S = 68.36
