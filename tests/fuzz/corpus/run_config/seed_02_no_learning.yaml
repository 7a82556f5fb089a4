# Default, but without learning what cannot be seen: every unknown voxel counts as Eq. 2 says.
learning:
  enabled: false
