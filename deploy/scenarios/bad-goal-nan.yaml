# Bad input through the operator API in a whole scene: a goal whose target x is not a number.
# The operator gateway must answer REJECTED with a reason; nothing moves, the robot stands.
name: bad-goal-nan
goals:
  - {target: [.nan, 0.0, 0.0]}
mode: lockstep
time_limit: 30
expect:
  fell: false
  goals_total: 1
  goals_succeeded: 0
  goals[0].status: REJECTED
  control.final_phase: IDLE
