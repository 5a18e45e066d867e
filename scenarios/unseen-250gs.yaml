# A feed GridSort's default model was not trained on (it saw S1's 100 g/s, models/README.md): S1's
# machine and mix at 250 g/s, half-way to S2. Scores GridSort against predictive tracking on the
# same particle stream (docs/results.md, "GridSort on feeds it was not trained on").
include: s1.yaml
name: unseen-250gs
# seed 1 (S1's); the model was trained on seed 1001 and scored on 2002 (models/README.md)
duration: 3.0             # s of feeding: ~1,900 particles, ~2.4 s of it with the belt fully loaded
feeder:
  mass_flow: 0.25         # kg/s; the fractions stay 0.7 / 0.3
