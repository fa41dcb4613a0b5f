# Table I's Static+Grid+FOV as shipped: the variant in the fast setup (configs/fast/static_grid_fov.yaml) under the
# campaign's recipe, with the policy scripts/table1.sh trained for it (models/table1/MANIFEST.md).
# `apnav eval --scenarios static_grid_fov` evaluates it (a name is looked up here first).
extends: [../fast/static_grid_fov.yaml, ../fragments/table1_recipe.yaml]
name: static_grid_fov
description: "Static+Grid+FOV, as trained by the Table I campaign (seed 0)"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/table1/policy_static_grid_fov_seed0.pt
