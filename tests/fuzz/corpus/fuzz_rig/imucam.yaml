%YAML:1.0
cam0:
  T_cam_imu:
    - [1.0, 0.0, 0.0, 0.0]
    - [0.0, 1.0, 0.0, 0.0]
    - [0.0, 0.0, 1.0, 0.0]
    - [0.0, 0.0, 0.0, 1.0]
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [461.629, 460.152, 362.68, 246.049]
  distortion_coeffs: [-0.0123, 0.0045, -0.00081, 0.00012]
  resolution: [752, 480]
cam1:
  T_cam_imu:
    - [1.0, 0.0, 0.0, 0.0]
    - [0.0, 1.0, 0.0, 0.0]
    - [0.0, 0.0, 1.0, 0.2]
    - [0.0, 0.0, 0.0, 1.0]
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [461.629, 460.152, 362.68, 246.049]
  distortion_coeffs: [-0.0123, 0.0045, -0.00081, 0.00012]
  resolution: [752, 480]
  timeshift_cam_imu: 0.001
