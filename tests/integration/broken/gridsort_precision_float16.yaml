# expect: algorithm.gridsort.precision | one of: auto, float32, bfloat16 | 'float16' | :6
include: ../../../scenarios/s1.yaml
algorithm:
  name: gridsort
  gridsort:
    precision: float16   # LibTorch's half precision is not offered on the CPU
