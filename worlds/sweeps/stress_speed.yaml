# Stress: forward speed 0.25 and 1.0 m/s, both ends of the issue's range (1.0 is the robots'
# limit; beyond it: stress_speed_beyond.yaml).
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/speed.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  navigation.forward_speed_mps: [0.25, 1.0]
x_label: "forward speed (m/s)"
