# The reference rig (reference.yaml) with microcontroller-sized cameras: the
# same two upright equidistant fisheyes, 0.2 m apart on a common axis, read
# out at 320 x 240 (a quarter of 1280 x 960 each way, e.g. 4 x 4 binned), so
# the focal length and principal point are a quarter of the reference's
# (f = 75 px; the pixel centre convention of rig.md: (639.5 + 0.5) / 4 - 0.5).
# The remap and matcher settings are the chapter's Table 1: 200 x 288, D = 16,
# 9 x 9. This is the rig of the Cortex-M firmware (examples/firmware).
cam0:
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [75.0, 75.0, 159.5, 119.5]
  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
  resolution: [320, 240]
cam1:
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [75.0, 75.0, 159.5, 119.5]
  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
  resolution: [320, 240]
  T_cn_cnm1:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.2]
  - [0.0, 0.0, 0.0, 1.0]
beeline:
  R_body_cam0:
  - [0.0, 0.0, 1.0]
  - [1.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0]
  remap:
    cols: 200
    rows: 288
    psi_min_deg: -100.0
    psi_max_deg: 100.0
    r_max: 3.5
  matcher:
    disparities: 16
    window: 9
