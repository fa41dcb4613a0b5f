# The reference implementation's episode instead of the paper's: 151 control steps (15.1 s) and the
# success judged at the time limit (within 1 m of the goal then, no crash; reference doc section 8),
# where the paper ends an episode on arrival and times it out after 10 s (docs/TASK.md).
env:
  episode_timeout_s: 15.1
  success_rule: at_timeout
