# expect: algorithm.gridsort.eject_probability | 1.5
include: ../../../scenarios/s1.yaml
algorithm:
  name: gridsort
  gridsort:
    eject_probability: 1.5   # a probability: must lie in [0, 1]
