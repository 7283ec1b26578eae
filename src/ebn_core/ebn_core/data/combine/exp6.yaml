# Experiment 6's tuning of the combined striker + avoidance network (the network
# `ebn experiment exp6` builds for its variants combined and combined-2):
#   ebn combine striker.yaml striker_avoid.yaml --importance avoid_obstacle=1.0,score=0.6 --tuning exp6 -o both.yaml
# The striker's network first, so the combination runs with its Pi (delta 0.1, theta 0.2 from
# goals/striker.yaml); the avoidance goal's relevance (an obstacle close and ahead) is its goals
# file's (goals/striker_avoid.yaml). Measured in docs/striker.md, experiment 6.
# inertia of activation: the selection's hysteresis at the edge of the avoidance cone (chosen on
# training-split situations, 2 resources: 33/40 and 30/40 at 3 and 5 obstacles, 29/40 and 26/40
# with the paper's beta 0.5)
parameters:
  beta: 0.8
