# Goals of the striker (PROTOCOL_STRIKER.md: the ball's centre crosses x = 4.5 inside the posts).
# A network sees only its percepts, so the goal is what the robot perceives when it scores: the
# ball at its front (it is pushing it) and the goal's centre (4.75, 0) close ahead. The robot's
# centre is ~0.45 m from that centre when the ball crosses the line; the soft widths are about one
# step's worth of walking (30 mm) and turning (6 deg), times a few.
#
# `score` alone is true only at the end of a demonstration: its activation reached no module that
# is executable during the long approach, and the network sent no action at all (0 %, see
# docs/striker.md). So the striker's sub-goals are goals too, as a person would state them: be on
# the ball's line to the goal (behind it), face the ball, be at the approach point P behind the
# ball; each is a proposition the demonstrations make true many times (named apart from the expert
# discretization's intervals), so the modules that make it true get goal links.
propositions:
  ball_at_robot:
    percept: ball.distance
    at_most: 300
    soft: 100
    description: the ball touches or nearly touches the robot's front (centre distance <= 300 mm)
  goal_near:
    percept: goal.distance
    at_most: 700
    soft: 150
    description: the goal's centre is within 700 mm (the ball is at the goal line)
  on_ball_line:
    percept: goal_ball.angle
    between: [-10, 10]
    soft: 10
    description: the ball and the goal lie in one direction (the robot is behind the ball on its line)
  ball_in_front:
    percept: ball.bearing
    between: [-10, 10]
    soft: 10
    description: the ball lies ahead (within 10 deg of the heading)
  near_p:
    percept: p.distance
    at_most: 150
    soft: 50
    description: the robot is at the approach point P (the teacher's "at P" is within 150 mm)
goals:
  - name: score
    condition: [ball_at_robot, goal_near]
    importance: 1.0
    relevance: []
  - name: lined_up
    condition: [on_ball_line]
    importance: 0.8
    relevance: []
  - name: facing_ball
    condition: [ball_in_front]
    importance: 0.6
    relevance: []
  - name: at_p
    condition: [near_p]
    importance: 0.6
    relevance: []
# Pi (the paper leaves it to the specialist). The paper's delta = 0.8 let conflictor links (a
# module's move leaves an interval that a strongly activated module needs) outweigh the weak
# successor paths of the approach: every executable module had negative activation. delta = 0.1
# keeps inhibition but lets the goals' paths win; theta = 0.2 lets a module run within a tick or
# two instead of waiting ~4 ticks for the threshold to decay (measured in docs/striker.md).
parameters: {delta: 0.1, theta: 0.2}
# With the tree's paths alone the network can only do what the tree does (one module is
# executable in a state); a module also for every action the teacher took in at least 15 % of a
# leaf's pairs lets the goals choose among the demonstrated actions (measured in docs/striker.md).
learning: {leaf_action_share: 0.2}
# The percepts the skill is split on: the ball, its line to the goal and the approach point P
# (the skill file's derived percepts). The goal's own distance and bearing are perceived (the
# goal score reads goal.distance) but not split: with them as well the tree and the network did
# worse on the validation situations (docs/striker.md).
percepts: [ball.distance, ball.bearing, goal_ball.angle, p.distance, p.bearing]
