"""The lima study's reference numbers (Lima et al. §4)."""

PAPER_F_X0 = 0.089202  # m, f(x0) (§4)
PAPER_BEST = 0.174153  # m, the SSA optimum (§4)
PAPER_SECONDS = 3030.0  # s on an Intel Core i7-2600 3.4 GHz (§4)
PAPER_ITERATIONS = 2942  # (§4)
