# src/: the thesis's stages as plain C++ on OpenCV and libusb, no GStreamer
# (gst/ wraps them). One folder per concept, each a small static library
# with its own tests under tests/unit/<folder>; src/README.md is the map.
core_inc = include_directories('.')

subdir('geometry')  # haptic_geometry_dep: rotations, small vectors, small SPD solves
subdir('features')  # haptic_features_dep: Shi-Tomasi, the tracker (thesis 3.1.1, 3.1.2)
subdir('motion')    # haptic_motion_dep: frame clock (Δt), flow velocity (eq. (1), (2), (9), (10))
subdir('region')    # haptic_region_dep: pointer to region (eq. (8a)/(8b)), region lock (5.2)
subdir('gain')      # haptic_gain_dep: linear and arctan laws (eq. (3)-(7), (12), (36)-(45))
subdir('pose')      # haptic_pose_dep: model file, camera, POSIT and solvePnP, Euler, velocity
subdir('spidar')    # haptic_spidar_dep: protocol, kinematics, tension QP, transports, servo
subdir('synth')     # haptic_synth_dep: scenes with exact ground truth
subdir('overlay')   # haptic_overlay_dep: tracks, region and force drawn on a frame
subdir('evdev')     # haptic_evdev_dep: force-feedback joysticks, wheels, gamepads (Linux evdev)
subdir('audio')     # haptic_audio_dep: force to a carrier's envelope for shakers and voice coils
subdir('hjif')      # haptic_hjif_dep: MPEG-I Haptics .hjif/.hmpg force tracks, no OpenCV
