# Experiment 3's tuning of the combined network, the variant the README reports as ours
# ("relevance + beta 0.8"): ebn combine go_to_ball.yaml avoid_obstacle.yaml
#   --importance avoid_obstacle=1.0,go_to_ball=0.6 --tuning exp3 -o both.yaml
# It gives the network `ebn experiment exp3` builds for that variant (experiments/behaviours.py).
propositions:
  # the go-to-ball goal is relevant only when no obstacle is near: gap from 480 to 580 mm soft,
  # just above the band in which the avoidance goal fades out
  no_obstacle_near:
    percept: obstacle.distance
    at_least: 580
    soft: 100
    description: "no obstacle within 480-580 mm (gap): the go-to-ball goal is relevant"
relevance:
  go_to_ball: [no_obstacle_near]
# inertia of activation: the selection's hysteresis, which a turn (leaving the gap as it is) cannot give
parameters:
  beta: 0.8
