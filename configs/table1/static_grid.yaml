# Table I's Static+Grid as shipped: the variant in the fast setup (configs/fast/static_grid.yaml) under the
# campaign's recipe, with the policy scripts/table1.sh trained for it (models/table1/MANIFEST.md).
# `apnav eval --scenarios static_grid` evaluates it (a name is looked up here first).
extends: [../fast/static_grid.yaml, ../fragments/table1_recipe.yaml]
name: static_grid
description: "Static+Grid, as trained by the Table I campaign (seed 0)"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/table1/policy_static_grid_seed0.pt
