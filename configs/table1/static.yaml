# Table I's Static as shipped: the variant in the fast setup (configs/fast/static.yaml) under the
# campaign's recipe, with the policy scripts/table1.sh trained for it (models/table1/MANIFEST.md).
# `apnav eval --scenarios static` evaluates it (a name is looked up here first).
extends: [../fast/static.yaml, ../fragments/table1_recipe.yaml]
name: static
description: "Static, as trained by the Table I campaign (seed 0)"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/table1/policy_static_seed0.pt
