# The paper's self-built robot with its default cameras (1.04 m high, 75 deg tilt).
robot:
  plugin: bonnbot
