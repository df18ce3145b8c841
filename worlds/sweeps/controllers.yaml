# IBVS against the PD baseline over the four shaped fields, both robots, flat and rough
# ground, three seeds. The fields are shortened (4 rows) so the 96 runs fit a 2-core machine.
seeds: [0, 1, 2]
run_time_limit_s: 900
set:
  world.field.rows: 4
grid:
  scenario: [../field1.yaml, ../field2.yaml, ../field3.yaml, ../field4.yaml]
  robot.plugin: [husky, bonnbot]
  world.terrain.amplitude_m: [0.0, 0.03]
  controller.plugin: [ibvs, pd]
