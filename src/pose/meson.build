# hapticpose: 6DOF pose from tracked model points (thesis 3.3): our POSIT,
# the cv::solvePnP methods, the thesis's Euler angles, linear and angular
# velocity. Plain C++ on OpenCV, no GStreamer.
haptic_pose = static_library('hapticpose',
  files(
    'euler.cpp',
    'posit.cpp',
    'model_file.cpp',
    'camera.cpp',
    'pose_estimator.cpp',
    'pose_velocity.cpp',
    'one_euro_filter.cpp',
    'track_reacquirer.cpp',
    'track_anchor.cpp',
    'pnp_refine.cpp',
  ),
  include_directories : core_inc,
  # nlohmann/json and libyaml read the model file (model_file.cpp); they
  # stay inside this library, its users see only OpenCV types.
  dependencies : [opencv_dep, haptic_geometry_dep, haptic_features_dep, nlohmann_json_dep, yaml_dep],
  pic : true)

haptic_pose_dep = declare_dependency(
  link_with : haptic_pose,
  include_directories : core_inc,
  dependencies : [opencv_dep, haptic_geometry_dep, haptic_features_dep])
