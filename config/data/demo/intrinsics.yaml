# Kinect-class camera of the demo scene (config/scenes/demo_three_objects.yaml)
fx: 525
fy: 525
cx: 319.5
cy: 239.5
