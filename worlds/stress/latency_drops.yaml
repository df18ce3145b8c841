# Stress, latency and dropped frames: every frame delivered 150 ms after its exposure and 20 %
# of the frames lost (faults_latency_drops.yaml on the stress field). Swept over 150 and 300 ms
# by worlds/sweeps/stress_latency.yaml.
include: [include/small_field.yaml, faults_latency_drops.yaml]
