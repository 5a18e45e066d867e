# expect: camera.sample_rate | whole number of DEM steps
include: ../../../scenarios/s1.yaml
camera:
  sample_rate: 7000.0    # 60000 / 7000 = 8.57 DEM steps of 1/60000 s
