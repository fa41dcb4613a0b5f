# Table I's Active+Grid+n_t as shipped: the variant in the fast setup (configs/fast/active_grid_nt.yaml) under the
# campaign's recipe, with the policy scripts/table1.sh trained for it (models/table1/MANIFEST.md).
# `apnav eval --scenarios active_grid_nt` evaluates it (a name is looked up here first).
extends: [../fast/active_grid_nt.yaml, ../fragments/table1_recipe.yaml]
name: active_grid_nt
description: "Active+Grid+n_t, as trained by the Table I campaign (seed 0)"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/table1/policy_active_grid_nt_seed0.pt
