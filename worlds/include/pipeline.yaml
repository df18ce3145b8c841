# The navigation pipeline every scenario shares: sim backend, ExG detector, IBVS controller.
backend:
  plugin: sim
  params:
    physics_rate_hz: 240
detector:
  plugin: exg
controller:
  plugin: ibvs
navigation:
  row_spacing_m: 0.5
  forward_speed_mps: 0.5
run:
  control_rate_hz: 20
  seed: 0
