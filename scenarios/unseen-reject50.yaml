# A feed GridSort's default model was not trained on (it saw 30 % brick, models/README.md): S1's
# machine at 100 g/s with half of the mass brick. Scores GridSort against predictive tracking on the
# same particle stream (docs/results.md, "GridSort on feeds it was not trained on").
include: s1.yaml
name: unseen-reject50
# seed 1 (S1's); the model was trained on seed 1001 and scored on 2002 (models/README.md)
duration: 4.0             # s of feeding: ~1,000 particles of each class
feeder:
  reject_fraction: 0.5    # mass fraction of brick (the classes to eject)
