# The learner settings of the ball-in-a-cup main job (compskill learn ... --config learner.yaml).
# critic.net_verdict and credit.search are compskill's defaults too, named here because this
# task's figures were measured with them; what this file does not name is compskill's default.
# docs/adding_a_skill.md ("The learner's settings") measures why.
critic:
  # A trial that ended in the failure place is a failure whatever the critic says: without
  # it, on the demonstrations of seed 2 the critic graded practice past 90 % after 44 trials
  # while the skill caught 84 of 100 fresh balls.
  net_verdict: true
credit:
  # The styles' weights searched as the arms of a bandit: the per-trial credit raised the
  # jerk style, which the robot's motors cannot perform, from 1 to 2.36 and lowered pump's.
  search: true
  cuts: [0.1, 0.02]
practice:
  max_trials: 100
  target: 0.9
  window: 20
