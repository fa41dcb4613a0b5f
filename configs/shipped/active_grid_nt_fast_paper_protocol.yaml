# Active+Grid+n_t in the fast training setup under the paper's own protocol (10 s episodes, success on
# arrival: active_grid_nt_fast.yaml's), with the policy trained under that protocol: one run from
# nothing, the mean of its plateau's nine snapshots (models/MANIFEST.md, docs/LEARNING.md). On 1,000
# episodes at 30 obstacles (seed 0) it beat the shipped policy, trained for the reference's success rule:
# 77.1 % against 73.5 % success, 10.0 % against 19.8 % crashes.
#   apnav eval --scenarios configs/shipped/active_grid_nt_fast_paper_protocol.yaml --obstacles 30 --episodes 1000
extends: active_grid_nt_fast.yaml
name: active_grid_nt_fast_paper_protocol
description: "Active+Grid+n_t, fast training setup, trained under the paper's 10 s episode"
policy:
  model: ../../models/policy_active_grid_nt_fast_paper_protocol.pt
