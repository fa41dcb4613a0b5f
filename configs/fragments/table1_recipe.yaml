# What the Table I campaign (scripts/table1.sh, docs/LEARNING.md) trains every variant under, beyond
# its variant and the fast setup: the reference's 15.1 s episode with success at its end, the
# reference's proximity form, a crash penalty of -100 and, where the variant has n_t, the authors'
# n_t on their map at 20 times their scale. Only the episode changes an evaluation's outcomes; the
# rewards make its returns the training's.
extends: [reference_episode.yaml]
rewards:
  proximity:
    form: reference
  collision:
    crash_penalty: -100
  info_gain:
    form: reference
    map: reference
    scale: 2000
