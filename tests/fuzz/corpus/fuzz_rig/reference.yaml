# The reference rig of docs (rig.md): two upright equidistant fisheye cameras
# of 1280 x 960 pixels, 0.2 m apart on a common optical axis, and the remap
# and matcher settings of the chapter's Table 1. A Kalibr camchain is a rig
# file as it is; the beeline section, and each of its keys, is optional.
cam0:                                # the front camera (origin of every 3D quantity)
  camera_model: pinhole
  distortion_model: equidistant      # Kalibr's name for the 4-coefficient Kannala-Brandt model
  intrinsics: [300.0, 300.0, 639.5, 479.5]      # fu, fv, pu, pv in pixels
  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]       # k1..k4 of theta_d = theta (1 + k1 theta^2 + ... + k4 theta^8)
  resolution: [1280, 960]                        # width, height
cam1:                                # the rear camera
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [300.0, 300.0, 639.5, 479.5]
  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
  resolution: [1280, 960]
  T_cn_cnm1:                         # Kalibr: takes points from cam0's frame to cam1's frame
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.2]             # the rear camera sits 0.2 m behind: points are 0.2 m further away
  - [0.0, 0.0, 0.0, 1.0]
beeline:
  R_body_cam0:                       # rotation taking cam0 coordinates to the body frame (x fwd, y right, z down)
  - [0.0, 0.0, 1.0]                  # here: camera x right, y down, z forward (an upright camera);
  - [1.0, 0.0, 0.0]                  # a camera mounted upside down, as in the chapter, has
  - [0.0, 1.0, 0.0]                  # [[0,0,1],[-1,0,0],[0,-1,0]]
  remap:                             # defaults: the chapter's Table 1
    cols: 200
    rows: 288
    psi_min_deg: -100.0
    psi_max_deg: 100.0
    r_max: 3.5
  matcher:
    disparities: 16
    window: 9
