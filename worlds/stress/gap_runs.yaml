# Stress, gaps: runs of missing plants 0.3-1.0 m long (the issue's "gaps up to 1 m") starting at
# 5 % of the plant positions, on top of 10 % single missing plants. Swept over runs of at most
# 1 and 2 m by worlds/sweeps/stress_gaps.yaml.
include: [include/small_field.yaml]
world:
  plants:
    missing_probability: 0.1
    gap_run_probability: 0.05
    gap_run_min_m: 0.3
    gap_run_max_m: 1.0
