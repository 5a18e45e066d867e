# Training data at high load for GridSort's default model: the training feed (S1's material, 70 %
# sand-lime brick / 30 % brick) at 400 g/s, a stream of its own. 400 g/s lies between the unseen
# 250 g/s scenario and S2's 500 g/s, so neither evaluation feed is the training feed. The paper trains
# on S1-like data only; this departs from it on purpose: a model trained at 100 g/s forecasts the
# crowded belt of S2 less well than the window model does (docs/results.md, S2's first 5 s).
include: training.yaml
name: training-dense
seed: 1003                # a stream of its own (training.yaml: 1001, the held-out feed: 2002)
duration: 15.0            # s: 2,800 frames after the belt has filled (~1 s), dataset in ~10 min
feeder:
  mass_flow: 0.4          # kg/s
