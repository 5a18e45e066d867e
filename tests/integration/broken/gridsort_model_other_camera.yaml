# expect: algorithm.gridsort.model | a model trained for this scenario's camera | differs in
include: ../../../scenarios/s1.yaml
# models/gridsort-fast-streaming.model was trained on the 408 x 293 px camera at 200 fps; a 512 px wide
# camera sees the belt at another scale, so the model must be refused, not run on it.
camera:
  resolution_px: [512, 368]
algorithm:
  name: gridsort
  gridsort:
    model: gridsort-fast-streaming.model
