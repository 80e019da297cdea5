# The learner settings of the ball-in-a-cup main job (compskill learn ... --config learner.yaml).
# Everything else is compskill's default; why each of these, measured, is in
# docs/adding_a_skill.md ("Tuning the learner for the task").
critic:
  # A trial whose net reached PF_fail is a failure whatever the success model says: the
  # mentor succeeds in 9 of 10 demonstrations, too few failures for the critic alone.
  net_verdict: true
credit:
  # The styles' weights searched as the arms of a bandit: the per-trial credit raised the
  # jerk style, which the robot's motors cannot perform, to the 5.0 cap.
  search: true
  cuts: [0.1, 0.02]
practice:
  max_trials: 100
  target: 0.9
  window: 20
