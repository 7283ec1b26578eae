# Experiment 6's tuning of the combined striker + avoidance network with two resources (translation
# and rotation: the network `ebn experiment exp6` builds for its variant combined-2):
#   ebn combine striker.yaml striker_avoid.yaml --importance avoid_obstacle=1.0,score=0.6 --tuning exp6_2 -o both.yaml
# The striker's network first (its Pi: delta 0.1, theta 0.2); the avoidance goal relevant with an
# obstacle close (0.2 m) and ahead (goals/striker_avoid.yaml). Measured in docs/striker.md,
# experiment 6 (validation: exp6's training-split situations 0-79).
propositions:
  path_clear:
    percept: obstacle.path
    at_least: 400
    soft: 200
    description: walking straight on, the robot would not touch the nearest obstacle within 200-400 mm
# With two resources the striker's walk kept the translation while the avoidance turned, and the
# robot walked into the obstacle it turned from: the striker's goals are relevant only while the
# straight walk is clear of the nearest obstacle (obstacle.path, the skill file's derived percept;
# validation: 62/80 vs 60/80 at 3 obstacles, 56/80 vs 50/80 at 5).
relevance:
  score: [path_clear]
  lined_up: [path_clear]
  facing_ball: [path_clear]
  at_p: [path_clear]
# inertia of activation (chosen on training-split situations, 2 resources: 33/40 and 30/40 at 3
# and 5 obstacles, 29/40 and 26/40 with the paper's beta 0.5)
parameters:
  beta: 0.8
