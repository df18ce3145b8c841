# Patchy gaps: poor emergence. 15 % of plant positions empty and runs of missing plants
# 0.3-1.0 m long starting at 3 % of the positions. Follows the "discontinuities in the crop
# row" variation of de Silva et al., "Vision based crop row navigation under varying field
# conditions in arable fields" (missing plants, gaps in the rows).
world:
  plants:
    missing_probability: 0.15
    gap_run_probability: 0.03
    gap_run_min_m: 0.3
    gap_run_max_m: 1.0
