# Default, but the learning reads only the visited views' expected voxels, not the frames'
# no-return pixels (learning.no_return: false): a voxel in front of open sky or of a background
# beyond the sensor's range keeps its full weight from every direction no visited view tried.
learning:
  no_return: false
