# Clearpath Husky A200 with its default camera setup (mast cameras at 0.4 m / 0.7 m, 75 deg
# tilt, 640x480, 70 deg FOV). No params here on purpose: a sweep that swaps robot.plugin gets
# each robot's own defaults.
robot:
  plugin: husky
