# The striker's goal (goals/striker.yaml) with the obstacle percepts perceived but not split:
# the striker network of experiment 6 ignores obstacles; the avoidance network handles them.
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
goals:
  - name: score
    condition: [ball_at_robot, goal_near]
    importance: 1.0
    relevance: []
percepts: [ball.distance, ball.bearing, goal.distance, goal.bearing, goal_ball.angle]
