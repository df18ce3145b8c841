# `cropnav drive` against the ros1 test peer: a Husky with small cameras (fast tests), ExG and
# IBVS. The peer publishes plain soil images, so the navigation drives blind in enter_row;
# enter_max_distance_m and headland_max_m are large so it keeps moving for the whole test.
include: [../../../worlds/include/husky.yaml]
backend:
  plugin: ros1
  params:
    startup_timeout_s: 10
    node_name: cropnav_test
robot:
  params:
    front_camera: {width_px: 160, height_px: 120}
    back_camera: {width_px: 160, height_px: 120}
detector:
  plugin: exg
controller:
  plugin: ibvs
navigation:
  forward_speed_mps: 0.5
  enter_max_distance_m: 100
  headland_max_m: 100
run:
  control_rate_hz: 20
  max_sim_time_s: 60
