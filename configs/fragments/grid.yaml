# +Grid: the 21^3 ego-centric occupancy grid is part of the observation.
observation:
  grid: true
