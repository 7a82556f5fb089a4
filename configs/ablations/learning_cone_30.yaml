# Default, but a miss discounts the voxel only for views within 30 degrees of the missed direction (learning.miss_cone_deg 30).
learning:
  miss_cone_deg: 30
