# The striker of PROTOCOL_STRIKER.md on noisy percepts (experiment 7): striker.yaml with temporal
# filters of the ball's and the goal's point. Everything but the name and the filters is
# striker.yaml's (extends: the percepts, derived percepts, step, actions, gamepad and goals).
format: ebn-skill
version: 1
extends: striker.yaml
name: striker_filtered
# Temporal filters (ebn_core/skills/filters.py): the ball's and the goal's point averaged over the
# steps (each step's measurement weighs 0.4), moved by the robot's commanded motion between steps,
# reset at each episode's start; striker.yaml's derived percepts are computed from the filtered values.
# On noisy percepts (experiment 7) the unfiltered network crossed its cells back and forth and timed
# out; gain 0.4 was chosen on validation situations (docs/striker.md, "Experiment 7: a temporal
# filter"). Without noise the filter costs: at 30 and 60 demonstrations and with two resources
# (a filtered ball lags behind a walking turn) the networks learned on it lost 20-40 points at the
# protocol's sizes (docs/striker.md, "Not done"), so experiments 5 and 6 use striker.yaml.
filters:
  ball: {of: [ball.distance, ball.bearing], gain: 0.4, motion: command, period_s: 0.1}
  goal: {of: [goal.distance, goal.bearing], gain: 0.4, motion: command, period_s: 0.1}
