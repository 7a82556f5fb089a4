# Default, but a miss discounts the voxel from every direction (miss_cone_deg 180), not only from within 30 degrees.
learning:
  miss_cone_deg: 180
