# +n_t: the information-gain reward for newly observed ground-truth voxels.
rewards:
  info_gain:
    enabled: true
