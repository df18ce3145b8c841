# A stuck camera driver: from 6 s both cameras deliver the same old frame (image and
# stamp) for good.
world:
  faults:
    freeze_from_s: 6.0
