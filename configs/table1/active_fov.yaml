# Table I's Active+FOV as shipped: the variant in the fast setup (configs/fast/active_fov.yaml) under the
# campaign's recipe, with the policy scripts/table1.sh trained for it (models/table1/MANIFEST.md).
# `apnav eval --scenarios active_fov` evaluates it (a name is looked up here first).
extends: [../fast/active_fov.yaml, ../fragments/table1_recipe.yaml]
name: active_fov
description: "Active+FOV, as trained by the Table I campaign (seed 0)"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/table1/policy_active_fov_seed0.pt
