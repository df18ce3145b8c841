# Cheap camera: a low-cost USB/board camera with a wide-angle lens (barrel distortion
# k1 -0.25, k2 0.06, slight decentring), 15 ms exposure (motion blur at driving speed), a small
# sensor (shot noise at 3000 e- full well, read noise 3 levels), slow auto-exposure and a
# drifting white balance, and JPEG at quality 40 over a narrow link. Follows the low-cost camera
# setups of the field robots in de Silva et al., "Vision based crop row navigation under
# varying field conditions in arable fields", and the JPEG-compressed consumer-camera photos
# of CRBD (Vidovic et al. 2016).
backend:
  params:
    camera:
      exposure_time_s: 0.015
      blur_samples: 3
      ae_target_level: 110
      ae_time_constant_s: 0.7
      wb_drift_std: 0.08
      wb_drift_time_s: 20
      full_well_e: 3000
      read_noise_levels: 3
      jpeg_quality: 40
robot:
  params:
    front_camera:
      k1: -0.25
      k2: 0.06
      p1: 0.001
      p2: -0.001
