// beeline: coaxial fisheye stereo guidance for small aircraft. Umbrella header.
//
// The pipeline, one header per stage (include only what a target needs:
// firmware that flashes precomputed tables needs remap/table.hpp and
// remap/remap.hpp, never the camera model):
//   camera/kannala_brandt.hpp  the generic fisheye model (table generation)
//   remap/generate.hpp         raw fisheye -> coaxial "equidistant ground" view tables
//   remap/remap.hpp            the table remap kernel (fixed point)
//   filter/scharr.hpp          Scharr prefilter
//   stereo/sad.hpp             1-D SAD matching, sub-pixel fit, bidirectional check
//   geometry/rays.hpp          the separable per-pixel ray table (Q14); rays_generate.hpp builds it
//   geometry/ranging.hpp       Eq. 2: K = b H / r_max, disparity -> radial distance, reprojection
//   geometry/clearance.hpp     collision-free cylinder, clearance profile, gorge balance
//   geometry/plane_fit.hpp     disparity-space ground-plane fit, closed form from integer sums
//   geometry/plane_fit_3d.hpp  the chapter's 3D total-least-squares fit (comparison)
//   geometry/ransac.hpp        RANSAC in disparity space (3-point minimal solve, MSAC, refits)
//   pipeline.hpp               one frame end to end, with static buffers
//   control/pid.hpp            PID: derivative on measurement, anti-windup, limits, bumpless engage
//   control/pid_q16.hpp        the same PID in Q16.16 fixed point
//   control/guidance.hpp       terrain following, repulsion from the cylinder, gorge centring
//   control/flight_control.hpp the cascades of Fig. 12 and the collapsed variant, one config struct
#pragma once

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"

#include "beeline/camera/kannala_brandt.hpp"
#include "beeline/filter/scharr.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/remap/table.hpp"
#include "beeline/stereo/sad.hpp"

#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/plane_fit_3d.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/rays.hpp"
#include "beeline/health/estimate.hpp"
#include "beeline/health/fault.hpp"
#include "beeline/health/frame_check.hpp"
#include "beeline/health/imu_check.hpp"
#include "beeline/pipeline.hpp"

#include "beeline/control/flight_control.hpp"
#include "beeline/control/guidance.hpp"
#include "beeline/control/pid.hpp"
#include "beeline/control/pid_q16.hpp"
