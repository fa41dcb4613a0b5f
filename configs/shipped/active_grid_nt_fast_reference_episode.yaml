# Active+Grid+n_t in the fast training setup under the reference implementation's episode (15.1 s,
# success judged at the time limit), with the policy trained for it: one run from nothing, the mean of
# its last six snapshots (models/MANIFEST.md, docs/LEARNING.md). The paper's episode (10 s, success on
# arrival) is active_grid_nt_fast.yaml's.
#   apnav eval --scenarios configs/shipped/active_grid_nt_fast_reference_episode.yaml --obstacles 0,10,20,30 --episodes 1000
extends: [active_grid_nt_fast.yaml, ../fragments/reference_episode.yaml]
name: active_grid_nt_fast_reference_episode
description: "Active+Grid+n_t, fast training setup, the reference's 15.1 s episode"
policy:
  model: ../../models/policy_active_grid_nt_fast_reference_episode_averaged.pt
