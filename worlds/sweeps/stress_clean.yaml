# Stress: the clean stress field (no condition), both robots: the reference the other stress
# sweeps are read against. The clean curved field is in stress.yaml (Husky) and
# stress_shapes.yaml (0.5 m amplitude, both robots).
scenario: ../stress/small_field.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
