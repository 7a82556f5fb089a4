# Default, but one ray per point into the map (map.discretize off, as paper mode and OctoMap's insertPointCloud default).
map:
  discretize: false
