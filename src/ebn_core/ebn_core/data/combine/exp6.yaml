# Experiment 6's tuning of the combined striker + avoidance network with one resource (the network
# `ebn experiment exp6` builds for its variant combined; exp6_2.yaml is combined-2's):
#   ebn combine striker.yaml striker_avoid.yaml --importance avoid_obstacle=1.0,score=0.6 --tuning exp6 -o both.yaml
# The striker's network first, so the combination runs with its Pi (delta 0.1, theta 0.2 from
# goals/striker.yaml); the avoidance goal is relevant with an obstacle close and ahead (its goals
# file, goals/striker_avoid.yaml), and here only once the obstacle is at hand. Measured in
# docs/striker.md, experiment 6 (validation: exp6's training-split situations 0-79).
propositions:
  obstacle_at_hand:
    percept: obstacle.distance
    at_most: 50
    soft: 30
    description: the nearest obstacle's gap is below 50 mm (fading out to 80 mm)
# Relevant from the teacher's 0.2 m, the avoidance goal turned the robot away from obstacles it
# would have passed beside, and with one resource it then turned to and fro at the edge of the
# avoidance cone for the rest of the episode (timeouts); from 50 mm it turns away only from an
# obstacle it is about to touch (validation, against 0.2 m: 63/80 vs 54/80 at 3 obstacles, 50/80
# vs 38/80 at 5). Turning on the spot needs no room; with two resources (walking round) it does,
# and the same relevance there did worse (41/80 vs 50/80 at 5), so exp6_2.yaml has not this.
relevance:
  avoid_obstacle: [obstacle_at_hand]
# inertia of activation: the selection's hysteresis at the edge of the avoidance cone (chosen on
# training-split situations, 2 resources: 33/40 and 30/40 at 3 and 5 obstacles, 29/40 and 26/40
# with the paper's beta 0.5)
parameters:
  beta: 0.8
