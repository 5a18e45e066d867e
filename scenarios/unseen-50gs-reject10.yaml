# A feed GridSort's default model was not trained on (it saw 100 g/s with 30 % brick,
# models/README.md): a thin feed, 50 g/s with a tenth of the mass brick, the case of a sorter
# cleaning an almost clean stream. Scores GridSort against predictive tracking on the same particle
# stream (docs/results.md, "GridSort on feeds it was not trained on").
include: s1.yaml
name: unseen-50gs-reject10
# seed 1 (S1's); the model was trained on seed 1001 and scored on 2002 (models/README.md)
duration: 8.0             # s of feeding: the brick share is small, so long enough for ~200 bricks
feeder:
  mass_flow: 0.05         # kg/s
  reject_fraction: 0.1    # mass fraction of brick (the classes to eject)
