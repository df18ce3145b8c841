# IBVS against the PD baseline over the four shaped fields, both robots, flat and rough
# ground, three seeds. The fields are cut to 4 rows of 10 m (their shapes kept) so the 96 runs
# fit a 2-core machine; the full-size fields run from `cropnav run worlds/fieldN.yaml`.
seeds: [0, 1, 2]
run_time_limit_s: 900
set:
  world.field.rows: 4
  world.field.row_length_m: 10
grid:
  scenario: [../field1.yaml, ../field2.yaml, ../field3.yaml, ../field4.yaml]
  robot.plugin: [husky, bonnbot]
  world.terrain.amplitude_m: [0.0, 0.03]
  controller.plugin: [ibvs, pd]
