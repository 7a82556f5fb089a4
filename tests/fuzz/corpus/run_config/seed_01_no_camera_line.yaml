# Default, but without the camera's straight line: joint-space paths only (direct segment, else RRT-Connect shortened).
planning:
  camera_line: false
