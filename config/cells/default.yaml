# Cell configuration: where the camera is in the robot frame.
# T_rcs_ccs maps camera (CCS) coordinates to robot-base (RCS) coordinates, 4x4
# row-major; its columns are the camera axes and origin in RCS.
# This example: the camera is 1.2 m in front of the robot base (RCS +x), 0.8 m
# above it, looking back towards the robot and down at 50 degrees:
#   optical axis (CCS z) = RCS (-cos 50, 0, -sin 50), image right (CCS x) = RCS +y.
T_rcs_ccs:
  - [0.0,  0.76604444, -0.64278761, 1.20]
  - [1.0,  0.0,         0.0,        0.00]
  - [0.0, -0.64278761, -0.76604444, 0.80]
  - [0.0,  0.0,         0.0,        1.00]
