# Stress: 1.25 m/s, beyond the issue's range and the robots' own limits: both robots' speed
# limit raised to 1.25 m/s and their wheel speed limit to 9 rad/s (1.49 m/s on the Husky's
# 0.165 m wheels, 1.35 m/s on the self-built robot's 0.15 m) so that the command is
# not clipped. Hypothetical robots, to see how the navigation breaks when the row end comes
# faster.
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field.
scenario: ../stress/speed.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
set:
  navigation.forward_speed_mps: 1.25
  robot.params.max_speed_mps: 1.25
  robot.params.max_wheel_speed_radps: 9
grid:
  robot.plugin: [husky, bonnbot]
