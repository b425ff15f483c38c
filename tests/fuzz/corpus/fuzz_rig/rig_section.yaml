cam0:
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [461.629, 460.152, 362.68, 246.049]
  distortion_coeffs: [-0.0123, 0.0045, -0.00081, 0.00012]
  resolution: [752, 480]
cam1:
  T_cn_cnm1:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.2]
  - [0.0, 0.0, 0.0, 1.0]
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [461.629, 460.152, 362.68, 246.049]
  distortion_coeffs: [-0.0123, 0.0045, -0.00081, 0.00012]
  resolution: [752, 480]
beeline:
  R_body_cam0:
  - [0.0, 0.0, 1.0]
  - [-1.0, 0.0, 0.0]
  - [0.0, -1.0, 0.0]
  remap: {cols: 64, rows: 32, psi_min_deg: -90.0, psi_max_deg: 90.0, r_max: 2.5}
  matcher: {disparities: 8, window: 5}
other_tool: {a: 1, b: [x, y]}
