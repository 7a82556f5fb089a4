# Default, but evaluations do not predict which rays return (learning.no_return_space: false):
# every ray that reaches an unknown voxel before an occupied one is expected to reveal it, as in
# the paper, also where it would end in open sky or in front of a background beyond range.
learning:
  no_return_space: false
