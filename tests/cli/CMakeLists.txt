# End-to-end tests of the beeline CLI: synthetic pairs matched against their
# truth along both axes, the PFM format checked by an independent reader, and
# every bad input ending with status 2, one line on stderr and no output file.
if(NOT TARGET beeline_cli)
  message(STATUS "beeline tests: CLI not built (BEELINE_BUILD_EXAMPLES=OFF), its tests are not registered")
  return()
endif()

add_executable(beeline_pfm_check pfm_check.cpp)
target_compile_features(beeline_pfm_check PRIVATE cxx_std_17)
target_compile_options(beeline_pfm_check PRIVATE ${BEELINE_WARNINGS})

set(_w ${CMAKE_CURRENT_BINARY_DIR}/work)
set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
set(_cli $<TARGET_FILE:beeline_cli>)
file(MAKE_DIRECTORY ${_w})

# cli_run(NAME RC ARGS... [STDERR_LINES n] [STDOUT_LINES n] [NO_FILES f...] [KEEP_FILES f...] [MAX_RMS x]
#         [SETUP fixture] [REQUIRES fixture...])
function(cli_run name rc)
  cmake_parse_arguments(PARSE_ARGV 2 A "" "STDERR_LINES;STDOUT_LINES;MAX_RMS;SETUP" "ARGS;NO_FILES;KEEP_FILES;REQUIRES")
  list(JOIN A_ARGS "|" _args)
  list(JOIN A_NO_FILES "|" _no)
  list(JOIN A_KEEP_FILES "|" _keep)
  set(_defs -DCMD=${_cli}|${_args} -DEXPECT_RC=${rc} -DNO_FILES=${_no} -DKEEP_FILES=${_keep})
  foreach(_k STDERR_LINES STDOUT_LINES MAX_RMS)
    if(DEFINED A_${_k})
      list(APPEND _defs -D${_k}=${A_${_k}})
    endif()
  endforeach()
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} ${_defs} -P ${_run})
  if(A_SETUP)
    set_tests_properties(cli_${name} PROPERTIES FIXTURES_SETUP ${A_SETUP})
  endif()
  if(A_REQUIRES)
    set_tests_properties(cli_${name} PROPERTIES FIXTURES_REQUIRED "${A_REQUIRES}")
  endif()
endfunction()

# ---- the working path, coaxial (axis y): 120 x 160, shift 3.3 px
cli_run(synth_y 0 ARGS synth-pair ${_w}/y --width 120 --height 160 --shift 3.3 --seed 11
        STDOUT_LINES 1 SETUP cli_pair_y)
add_test(NAME cli_truth_format_y COMMAND beeline_pfm_check truth ${_w}/y/truth.pfm 120 160 3.3 y)
set_tests_properties(cli_truth_format_y PROPERTIES FIXTURES_REQUIRED cli_pair_y)
cli_run(match_y 0 ARGS match ${_w}/y/front.png ${_w}/y/rear.png -o ${_w}/y/disparity.pfm --png ${_w}/y/disparity.png
        --truth ${_w}/y/truth.pfm
        STDOUT_LINES 1 STDERR_LINES 0 MAX_RMS 0.15 REQUIRES cli_pair_y SETUP cli_match_y)
add_test(NAME cli_disparity_y COMMAND beeline_pfm_check disparity ${_w}/y/disparity.pfm 120 160 3.3 0.1 0.7)
set_tests_properties(cli_disparity_y PROPERTIES FIXTURES_REQUIRED cli_match_y)
# A tall, narrow window (rows along the search, columns across it).
cli_run(match_y_tall 0 ARGS match ${_w}/y/front.png ${_w}/y/rear.png -o ${_w}/y/tall.pfm --window 21 --window-cols 5
        --truth ${_w}/y/truth.pfm STDOUT_LINES 1 STDERR_LINES 0 MAX_RMS 0.15 REQUIRES cli_pair_y)
cli_run(match_y_raw 0 ARGS match ${_w}/y/front.png ${_w}/y/rear.png -o ${_w}/y/raw.pfm --no-prefilter --no-lr-check
        --truth ${_w}/y/truth.pfm STDOUT_LINES 1 MAX_RMS 0.3 REQUIRES cli_pair_y)

# ---- Middlebury convention (axis x): left x matches right x - d; 160 x 120, shift 5.6 px
cli_run(synth_x 0 ARGS synth-pair ${_w}/x --width 160 --height 120 --shift 5.6 --seed 12 --axis x
        STDOUT_LINES 1 SETUP cli_pair_x)
add_test(NAME cli_truth_format_x COMMAND beeline_pfm_check truth ${_w}/x/truth.pfm 160 120 5.6 x)
set_tests_properties(cli_truth_format_x PROPERTIES FIXTURES_REQUIRED cli_pair_x)
cli_run(match_x 0 ARGS match ${_w}/x/left.png ${_w}/x/right.png --axis x -o ${_w}/x/disparity.pfm
        --truth ${_w}/x/truth.pfm --disparities 12 --window 7
        STDOUT_LINES 1 STDERR_LINES 0 MAX_RMS 0.15 REQUIRES cli_pair_x SETUP cli_match_x)
add_test(NAME cli_disparity_x COMMAND beeline_pfm_check disparity ${_w}/x/disparity.pfm 160 120 5.6 0.1 0.7)
set_tests_properties(cli_disparity_x PROPERTIES FIXTURES_REQUIRED cli_match_x)

# ---- help is not an error
cli_run(help 0 ARGS --help)
cli_run(match_help 0 ARGS match --help)

# ---- bad inputs: status 2, one line on stderr, no output file
cli_run(synth_small 0 ARGS synth-pair ${_w}/small --width 32 --height 12 --shift 2 SETUP cli_pair_small)
set(_f ${_w}/y/front.png)
set(_r ${_w}/y/rear.png)
set(_bad ${_w}/bad.pfm)
set(_bad_png ${_w}/bad.png)
function(cli_bad name)
  cli_run(bad_${name} 2 ARGS ${ARGN} STDERR_LINES 1 STDOUT_LINES 0 NO_FILES ${_bad} ${_bad_png}
          REQUIRES cli_pair_y cli_pair_small)
endfunction()
cli_bad(no_subcommand)
cli_bad(unknown_subcommand frobnicate)
cli_bad(missing_left match ${_w}/none.png ${_r} -o ${_bad})
cli_bad(missing_right match ${_f} ${_w}/none.png -o ${_bad})
cli_bad(not_an_image match ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt ${_r} -o ${_bad})
cli_bad(pfm_as_image match ${_w}/y/truth.pfm ${_r} -o ${_bad})
cli_bad(size_mismatch match ${_f} ${_w}/small/rear.png -o ${_bad})
cli_bad(no_output match ${_f} ${_r})
cli_bad(missing_operand match ${_f} -o ${_bad})
cli_bad(unknown_option match ${_f} ${_r} -o ${_bad} --bogus)
cli_bad(axis match ${_f} ${_r} -o ${_bad} --axis z)
cli_bad(window_even match ${_f} ${_r} -o ${_bad} --window 4)
cli_bad(prefilter_shift match ${_f} ${_r} -o ${_bad} --prefilter-shift 9)
cli_bad(window_small match ${_f} ${_r} -o ${_bad} --window 1)
cli_bad(window_large match ${_f} ${_r} -o ${_bad} --window 17)
cli_bad(window_text match ${_f} ${_r} -o ${_bad} --window nine)
cli_bad(window_rows_large match ${_f} ${_r} -o ${_bad} --window 33 --window-cols 3)
cli_bad(window_cols_even match ${_f} ${_r} -o ${_bad} --window 9 --window-cols 4)
cli_bad(window_cols_large match ${_f} ${_r} -o ${_bad} --window 9 --window-cols 17)
cli_bad(window_area match ${_f} ${_r} -o ${_bad} --window 31 --window-cols 9)
# Transposed (axis x), the small pair is 12 wide: no room for 15 columns.
cli_bad(window_cols_vs_image match ${_w}/small/front.png ${_w}/small/rear.png -o ${_bad} --window 3 --window-cols 15
        --axis x --disparities 2)
cli_bad(window_vs_image match ${_w}/small/front.png ${_w}/small/rear.png -o ${_bad} --window 13 --disparities 2)
cli_bad(disparities_zero match ${_f} ${_r} -o ${_bad} --disparities 0)
cli_bad(disparities_large match ${_f} ${_r} -o ${_bad} --disparities 65)
cli_bad(disparities_extent_y match ${_w}/small/front.png ${_w}/small/rear.png -o ${_bad} --window 3 --disparities 12)
cli_bad(disparities_extent_x match ${_w}/small/front.png ${_w}/small/rear.png -o ${_bad} --window 3 --axis x
        --disparities 32)
cli_bad(tolerance_negative match ${_f} ${_r} -o ${_bad} --lr-tolerance -1)
cli_bad(tolerance_and_no_check match ${_f} ${_r} -o ${_bad} --lr-tolerance 1 --no-lr-check)
cli_bad(uniqueness_negative match ${_f} ${_r} -o ${_bad} --uniqueness -5)
cli_bad(texture_negative match ${_f} ${_r} -o ${_bad} --texture -1)
cli_bad(truth_missing match ${_f} ${_r} -o ${_bad} --truth ${_w}/none.pfm)
cli_bad(truth_size match ${_f} ${_r} -o ${_bad} --truth ${_w}/small/truth.pfm)
cli_bad(truth_not_pfm match ${_f} ${_r} -o ${_bad} --truth ${_f})
cli_bad(output_folder_missing match ${_f} ${_r} -o ${_w}/none/out.pfm --png ${_bad_png})
# The PFM could be written but the PNG cannot: neither may remain.
cli_bad(png_folder_missing match ${_f} ${_r} -o ${_bad} --png ${_w}/none/vis.png)
# A failed run replaces no existing output: the earlier PFM and PNG stay as they were.
cli_run(bad_keeps_old_outputs 2 ARGS match ${_f} ${_r} -o ${_w}/y/disparity.pfm --png ${_w}/y/disparity.png
        --window 9 --truth ${_w}/small/truth.pfm
        STDERR_LINES 1 KEEP_FILES ${_w}/y/disparity.pfm ${_w}/y/disparity.png REQUIRES cli_match_y cli_pair_small)
cli_run(bad_png_keeps_old_pfm 2 ARGS match ${_f} ${_r} -o ${_w}/y/disparity.pfm --png ${_w}/none/vis.png
        STDERR_LINES 1 KEEP_FILES ${_w}/y/disparity.pfm REQUIRES cli_match_y)
cli_bad(synth_shift_negative synth-pair ${_w}/bad_synth --shift -1)
cli_bad(synth_shift_extent synth-pair ${_w}/bad_synth --height 20 --shift 20)
cli_bad(synth_width synth-pair ${_w}/bad_synth --width 0)
cli_bad(synth_axis synth-pair ${_w}/bad_synth --axis q)
cli_bad(synth_seed synth-pair ${_w}/bad_synth --seed -3)
# No file of a failed synth-pair remains.
cli_run(bad_synth_no_files 2 ARGS synth-pair ${_w}/bad_synth2 --shift 300
        STDERR_LINES 1 NO_FILES ${_w}/bad_synth2/front.png ${_w}/bad_synth2/rear.png ${_w}/bad_synth2/truth.pfm)

# ---- beeline fit: synthetic ground planes (Table 1 geometry, 0.25 px noise) and the bad inputs
add_executable(beeline_plane_pfm plane_pfm.cpp)
target_link_libraries(beeline_plane_pfm PRIVATE beeline::beeline)
target_include_directories(beeline_plane_pfm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)  # plane_synth.hpp
target_compile_options(beeline_plane_pfm PRIVATE ${BEELINE_WARNINGS})
set(_fw ${_w}/fit)
file(MAKE_DIRECTORY ${_fw})
add_test(NAME cli_fit_maps COMMAND ${CMAKE_COMMAND} -E chdir ${_fw} sh -c
  "$<TARGET_FILE:beeline_plane_pfm> plane plane.pfm 10 -5 4 7 && $<TARGET_FILE:beeline_plane_pfm> obstacle obstacle.pfm -12 6 8 8 && $<TARGET_FILE:beeline_plane_pfm> nan nan.pfm && $<TARGET_FILE:beeline_plane_pfm> zeros zeros.pfm && $<TARGET_FILE:beeline_plane_pfm> inf inf.pfm && $<TARGET_FILE:beeline_plane_pfm> small small.pfm")
set_tests_properties(cli_fit_maps PROPERTIES FIXTURES_SETUP cli_fit_maps)
function(cli_fit_check name expect)
  list(JOIN ARGN "|" _args)
  add_test(NAME cli_fit_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${_cli}|fit|${_args}" "-DEXPECT=${expect}"
           -P ${CMAKE_CURRENT_SOURCE_DIR}/check_fit_json.cmake)
  set_tests_properties(cli_fit_${name} PROPERTIES FIXTURES_REQUIRED cli_fit_maps)
endfunction()
cli_fit_check(closed_form "status=ok|method=closed_form|roll_deg~10~0.5|pitch_deg~-5~0.5|height_m~4~0.08|points>40000|cylinder_radius_m~2.8~0.25"
              ${_fw}/plane.pfm)
cli_fit_check(ransac "status=ok|method=ransac|roll_deg~-12~0.5|pitch_deg~6~0.5|height_m~8~0.16|inliers>20000"
              ${_fw}/obstacle.pfm --ransac --seed 5)
# Table 1 spelled out gives the same answer as the defaults.
cli_fit_check(explicit_defaults "status=ok|roll_deg~10~0.5|height_m~4~0.08"
              ${_fw}/plane.pfm --baseline-mm 200 --cols 200 --rows 288 --psi-min-deg -100 --psi-max-deg 100 --r-max 3.5)
cli_run(fit_help 0 ARGS fit --help)
function(cli_fit_bad name stdout_lines)
  cli_run(bad_fit_${name} 2 ARGS fit ${ARGN} STDERR_LINES 1 STDOUT_LINES ${stdout_lines} REQUIRES cli_fit_maps)
endfunction()
cli_fit_bad(missing 0 ${_fw}/none.pfm)
cli_fit_bad(not_pfm 0 ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt)
cli_fit_bad(size_mismatch 0 ${_fw}/small.pfm)
cli_fit_bad(cols_mismatch 0 ${_fw}/plane.pfm --cols 100)
cli_fit_bad(non_finite 0 ${_fw}/inf.pfm)
cli_fit_bad(r_max 0 ${_fw}/plane.pfm --r-max 9)
cli_fit_bad(psi_range 0 ${_fw}/plane.pfm --psi-min-deg 10 --psi-max-deg 10)
cli_fit_bad(baseline_negative 0 ${_fw}/plane.pfm --baseline-mm -200)
cli_fit_bad(baseline_text 0 ${_fw}/plane.pfm --baseline-mm wide)
cli_fit_bad(no_operand 0)
# A readable map the fit cannot use: the JSON with its status, and the error line.
cli_fit_bad(too_few_points 1 ${_fw}/nan.pfm)
cli_fit_bad(plane_at_infinity 1 ${_fw}/zeros.pfm)
cli_fit_bad(too_few_points_ransac 1 ${_fw}/nan.pfm --ransac)

# ---- render: synthetic raw frames and truth (cmd_render.cpp)
cli_run(render_arena 0 ARGS render --scene arena -o ${_w}/render_arena --width 320 --height 240 --supersample 1
        STDOUT_LINES 1 STDERR_LINES 0)
cli_run(render_terrain 0 ARGS render --scene terrain -o ${_w}/render_terrain --width 160 --height 120 --supersample 1
        --pitch-deg 3 --roll-deg -4 --height-m 6 --noise 2 --gorge --obstacle --rear-error-deg 0.1 0 0
        STDOUT_LINES 1 STDERR_LINES 0)
set(_rb ${_w}/bad_render)
function(cli_bad_render name)
  cli_run(bad_render_${name} 2 ARGS render ${ARGN} STDERR_LINES 1 STDOUT_LINES 0
          NO_FILES ${_rb}/front.png ${_rb}/rear.png ${_rb}/truth.json ${_rb}/truth_range.pfm ${_rb}/truth_disparity.pfm)
endfunction()
cli_bad_render(no_scene -o ${_rb})
cli_bad_render(scene --scene moon -o ${_rb})
cli_bad_render(no_output --scene arena)
cli_bad_render(width --scene arena -o ${_rb} --width 10)
cli_bad_render(height_text --scene arena -o ${_rb} --height tall)
cli_bad_render(supersample --scene arena -o ${_rb} --supersample 0)
cli_bad_render(arena_height --scene arena -o ${_rb} --height-m 1.5)
cli_bad_render(arena_x --scene arena -o ${_rb} --x-m 2)
cli_bad_render(terrain_height --scene terrain -o ${_rb} --height-m -1)
cli_bad_render(pitch --scene terrain -o ${_rb} --pitch-deg 90)
cli_bad_render(noise --scene arena -o ${_rb} --noise -1)
cli_bad_render(baseline --scene arena -o ${_rb} --baseline-m 0)
cli_bad_render(rear_error --scene arena -o ${_rb} --rear-error-deg 1 2)
cli_bad_render(gorge_in_arena --scene arena -o ${_rb} --gorge)
cli_bad_render(seed --scene arena -o ${_rb} --seed -3)

# ---- beeline demo: a short flight (1 s at 20 Hz), its CSV, plots and summary, and the bad options
add_test(NAME cli_demo_short COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DDIR=${_w}/demo -DMODE=closed
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_demo.cmake)
add_test(NAME cli_demo_short_scripted COMMAND ${CMAKE_COMMAND} -DCLI=${_cli} -DDIR=${_w}/demo_scripted -DMODE=scripted
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_demo.cmake)
set_tests_properties(cli_demo_short cli_demo_short_scripted PROPERTIES TIMEOUT 120)
set(_bad_demo ${_w}/bad_demo)
function(cli_bad_demo name)
  cli_run(bad_demo_${name} 2 ARGS demo -o ${_bad_demo} ${ARGN} STDERR_LINES 1 STDOUT_LINES 0
          NO_FILES ${_bad_demo}/demo.csv ${_bad_demo}/summary.md)
endfunction()
cli_bad_demo(seconds_zero --seconds 0)
cli_bad_demo(seconds_text --seconds ten)
cli_bad_demo(seconds_nan --seconds nan)
cli_bad_demo(rate_zero --rate 0)
cli_bad_demo(rate_high --rate 1000)
cli_bad_demo(raw_width_small --raw-width 10)
cli_bad_demo(raw_height_large --raw-height 5000)
cli_bad_demo(seed_negative --seed -1)
cli_bad_demo(threads_zero --threads 0)
cli_bad_demo(noise_negative --noise -1)
cli_bad_demo(r_max_large --r-max 9)
cli_bad_demo(texture_negative --texture -5)
cli_bad_demo(fit_r_max_above_r_max --r-max 1.5 --fit-r-max 2)
cli_bad_demo(ransac_threshold_zero --ransac-threshold 0)
cli_bad_demo(unknown_option --bogus)
cli_run(bad_demo_output_is_a_file 2 ARGS demo -o ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt STDERR_LINES 1 STDOUT_LINES 0)

# ---- beeline fly: a short run of the closed-loop protocol with the perfect estimate (the
# pipeline's run is the unit test ClosedLoop.ProtocolThroughThePipelineMeetsTheGoals), and bad options
cli_run(fly_short 0 ARGS fly -o ${_w}/fly --engagements 2 --seconds 2 --vision perfect)
cli_run(bad_fly_engagements 2 ARGS fly -o ${_w}/fly_bad --engagements 0 STDERR_LINES 1 STDOUT_LINES 0
        NO_FILES ${_w}/fly_bad/fly.csv)
cli_run(bad_fly_layout 2 ARGS fly -o ${_w}/fly_bad --layout sideways STDERR_LINES 1 STDOUT_LINES 0
        NO_FILES ${_w}/fly_bad/fly.csv)
cli_run(bad_fly_rate 2 ARGS fly -o ${_w}/fly_bad --rate -3 STDERR_LINES 1 STDOUT_LINES 0 NO_FILES ${_w}/fly_bad/fly.csv)
cli_run(bad_fly_estimate 2 ARGS fly -o ${_w}/fly_bad --estimate later STDERR_LINES 1 STDOUT_LINES 0
        NO_FILES ${_w}/fly_bad/fly.csv)
cli_run(fly_short_frame 0 ARGS fly -o ${_w}/fly_frame --engagements 2 --seconds 2 --vision perfect --estimate frame)

# ---- calibrate-stereo (cmd_calibrate.cpp): a known rear misalignment recovered from rendered frames of a
# distant scene, and the bad inputs. The frames: terrain 10 m below with a 1 mm baseline, i.e. parallax
# b / rho <= 1e-4 rad, the same as a 0.2 m baseline 2 km up (the scenes are scale-free but for the baseline).
get_target_property(_cli_defs beeline_cli COMPILE_DEFINITIONS)
if(NOT "BEELINE_HAVE_CALIBRATE=1" IN_LIST _cli_defs OR NOT BEELINE_HAVE_CALIBRATION_IO)
  message(STATUS "beeline tests: calibrate-stereo not built (NLopt missing), its tests are not registered")
  return()
endif()
# cli_write_rig(FILE F CX CY W H [TAIL]): a rig file of two upright equidistant fisheye cameras
# (sim::default_fisheye: focal length F, centre CX, CY, W x H) 0.2 m apart, TAIL appended.
function(cli_write_rig file f cx cy w h)
  set(_cam "  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [${f}, ${f}, ${cx}, ${cy}]
  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
  resolution: [${w}, ${h}]
")
  file(WRITE ${file} "cam0:
${_cam}cam1:
${_cam}  T_cn_cnm1:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.2]
  - [0.0, 0.0, 0.0, 1.0]
${ARGN}")
endfunction()
add_executable(beeline_rig_rotation_check rig_rotation_check.cpp)
target_link_libraries(beeline_rig_rotation_check PRIVATE beeline::beeline ${NLOPT_LIBRARIES} yaml-cpp
                      nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
target_compile_options(beeline_rig_rotation_check PRIVATE ${BEELINE_WARNINGS})
set(_cw ${_w}/calib)
file(MAKE_DIRECTORY ${_cw})
# The rig of the rendered frames: sim::default_fisheye(320, 240), f = 75 px, centre (159.5, 119.5).
cli_write_rig(${_cw}/rig.yaml 75.0 159.5 119.5 320 240)
cli_run(calib_frames 0 ARGS render --scene terrain -o ${_cw}/frames --width 320 --height 240 --supersample 1
        --height-m 10 --baseline-m 0.001 --roll-deg 2 --rear-error-deg 0.6 -0.9 1.2
        STDOUT_LINES 1 STDERR_LINES 0 SETUP cli_calib_frames)
cli_run(calibrate_stereo 0 ARGS calibrate-stereo ${_cw}/frames/front.png ${_cw}/frames/rear.png --rig ${_cw}/rig.yaml
        -o ${_cw}/refined.yaml STDOUT_LINES 1 REQUIRES cli_calib_frames SETUP cli_calib_refined)
add_test(NAME cli_calibrate_stereo_recovers COMMAND beeline_rig_rotation_check ${_cw}/refined.yaml 0.6 -0.9 1.2 0.1)
set_tests_properties(cli_calibrate_stereo_recovers PROPERTIES FIXTURES_REQUIRED cli_calib_refined)
# A second run from the refined rig, in place: it stays put (and is quiet).
cli_run(calibrate_stereo_refined_in_place 0 ARGS calibrate-stereo ${_cw}/frames/front.png ${_cw}/frames/rear.png
        --rig ${_cw}/refined.yaml -o ${_cw}/refined.yaml --quiet STDOUT_LINES 1 STDERR_LINES 0
        REQUIRES cli_calib_refined SETUP cli_calib_in_place)
add_test(NAME cli_calibrate_stereo_in_place_recovers
         COMMAND beeline_rig_rotation_check ${_cw}/refined.yaml 0.6 -0.9 1.2 0.1)
set_tests_properties(cli_calibrate_stereo_in_place_recovers PROPERTIES FIXTURES_REQUIRED cli_calib_in_place)
cli_run(calibrate_stereo_help 0 ARGS calibrate-stereo --help)
set(_cf ${_cw}/frames/front.png)
set(_cr ${_cw}/frames/rear.png)
set(_co ${_cw}/bad.yaml)
function(cli_bad_calib name)
  cli_run(bad_calib_${name} 2 ARGS calibrate-stereo ${ARGN} STDERR_LINES 1 STDOUT_LINES 0 NO_FILES ${_co}
          REQUIRES cli_calib_frames)
endfunction()
cli_bad_calib(no_rig ${_cf} ${_cr} -o ${_co})
cli_bad_calib(no_output ${_cf} ${_cr} --rig ${_cw}/rig.yaml)
cli_bad_calib(missing_operand ${_cf} --rig ${_cw}/rig.yaml -o ${_co})
cli_bad_calib(rig_missing ${_cf} ${_cr} --rig ${_cw}/none.yaml -o ${_co})
cli_bad_calib(rig_not_yaml ${_cf} ${_cr} --rig ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt -o ${_co})
cli_bad_calib(front_missing ${_cw}/none.png ${_cr} --rig ${_cw}/rig.yaml -o ${_co})
cli_bad_calib(rear_not_an_image ${_cf} ${_cw}/rig.yaml --rig ${_cw}/rig.yaml -o ${_co})
# The reference rig is 1280 x 960, the frames 320 x 240: check_frame_sizes names cam0.resolution.
cli_bad_calib(frame_sizes ${_cf} ${_cr} --rig ${PROJECT_SOURCE_DIR}/examples/rigs/reference.yaml -o ${_co})
cli_bad_calib(bound_zero ${_cf} ${_cr} --rig ${_cw}/rig.yaml -o ${_co} --bound-deg 0)
cli_bad_calib(bound_large ${_cf} ${_cr} --rig ${_cw}/rig.yaml -o ${_co} --bound-deg 90)
cli_bad_calib(levels_zero ${_cf} ${_cr} --rig ${_cw}/rig.yaml -o ${_co} --levels 0)
cli_bad_calib(grid_scale ${_cf} ${_cr} --rig ${_cw}/rig.yaml -o ${_co} --grid-scale 9)
cli_bad_calib(max_evaluations ${_cf} ${_cr} --rig ${_cw}/rig.yaml -o ${_co} --max-evaluations 5)
cli_bad_calib(unknown_option ${_cf} ${_cr} --rig ${_cw}/rig.yaml -o ${_co} --bogus)
cli_bad_calib(output_folder_missing ${_cf} ${_cr} --rig ${_cw}/rig.yaml -o ${_cw}/none/out.yaml --quiet)
# A failed run leaves an existing output as it was.
cli_run(bad_calib_keeps_old_output 2 ARGS calibrate-stereo ${_cf} ${_cr}
        --rig ${PROJECT_SOURCE_DIR}/examples/rigs/reference.yaml -o ${_cw}/rig.yaml
        STDERR_LINES 1 STDOUT_LINES 0 KEEP_FILES ${_cw}/rig.yaml REQUIRES cli_calib_frames)


# ---- beeline run (cmd_run.cpp): the pipeline on one rendered raw pair (terrain 640 x 480, f = 150 px,
# the demo's layout with r_max 1.5), its JSON against the renderer's exact fit of the ground (truth.json),
# and against `beeline fit` on the disparities it wrote; then the bad inputs.
set(_rw ${_w}/run)
file(MAKE_DIRECTORY ${_rw})
cli_write_rig(${_rw}/rig.yaml 150.0 319.5 239.5 640 480 "beeline:
  remap:
    r_max: 1.5
")
add_executable(beeline_json_near json_near.cpp)
target_link_libraries(beeline_json_near PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(beeline_json_near PRIVATE ${BEELINE_WARNINGS})
cli_run(run_frames 0 ARGS render --scene terrain -o ${_rw}/frames --width 640 --height 480 --supersample 1 --noise 2
        --r-max 1.5 --roll-deg 4 --pitch-deg -2 --height-m 10 STDOUT_LINES 1 STDERR_LINES 0 SETUP cli_run_frames)
add_test(NAME cli_run_ransac COMMAND sh -c "\"$1\" run \"$2/frames/front.png\" \"$2/frames/rear.png\" --rig \"$2/rig.yaml\" --ransac --texture 400 --disparity \"$2/disp.pfm\" --remapped \"$2/remapped.png\" > \"$2/run.json\""
         sh ${_cli} ${_rw})
set_tests_properties(cli_run_ransac PROPERTIES FIXTURES_REQUIRED cli_run_frames FIXTURES_SETUP cli_run_json)
# At 640 x 480 the far rows are blurred and the truth fits every ground pixel while the estimate fits the
# valid ones (the README's demo section): about 1 deg roll, 2 deg pitch and 4 % height off here.
add_test(NAME cli_run_against_truth COMMAND beeline_json_near ${_rw}/run.json ${_rw}/frames/truth.json
         roll_deg=local_plane.fit.roll_deg~2 pitch_deg=local_plane.fit.pitch_deg~3 height_m=local_plane.fit.height_m~6%)
set_tests_properties(cli_run_against_truth PROPERTIES FIXTURES_REQUIRED cli_run_json)
# The same map through `beeline fit` gives the same JSON, byte for byte.
add_test(NAME cli_run_same_as_fit COMMAND sh -c "\"$1\" fit \"$2/disp.pfm\" --r-max 1.5 --ransac --seed 1 > \"$2/fit.json\" && cmp \"$2/fit.json\" \"$2/run.json\""
         sh ${_cli} ${_rw})
set_tests_properties(cli_run_same_as_fit PROPERTIES FIXTURES_REQUIRED cli_run_json)
set(_rf ${_rw}/frames/front.png)
set(_rr ${_rw}/frames/rear.png)
function(cli_bad_run name)
  cli_run(bad_run_${name} 2 ARGS run ${ARGN} STDERR_LINES 1 STDOUT_LINES 0 NO_FILES ${_rw}/bad.pfm REQUIRES cli_run_frames)
endfunction()
cli_bad_run(no_rig ${_rf} ${_rr} --disparity ${_rw}/bad.pfm)
cli_bad_run(rig_missing ${_rf} ${_rr} --rig ${_rw}/none.yaml --disparity ${_rw}/bad.pfm)
cli_bad_run(rig_not_yaml ${_rf} ${_rr} --rig ${_rf} --disparity ${_rw}/bad.pfm)
cli_bad_run(frame_missing ${_rw}/none.png ${_rr} --rig ${_rw}/rig.yaml --disparity ${_rw}/bad.pfm)
cli_bad_run(frame_not_image ${_rw}/rig.yaml ${_rr} --rig ${_rw}/rig.yaml --disparity ${_rw}/bad.pfm)
# The reference rig is 1280 x 960: the frames do not fit it.
cli_bad_run(frame_size ${_rf} ${_rr} --rig ${PROJECT_SOURCE_DIR}/examples/rigs/reference.yaml --disparity ${_rw}/bad.pfm)
cli_bad_run(texture ${_rf} ${_rr} --rig ${_rw}/rig.yaml --texture -5 --disparity ${_rw}/bad.pfm)
cli_bad_run(output_folder_missing ${_rf} ${_rr} --rig ${_rw}/rig.yaml --disparity ${_rw}/no/such/bad.pfm)

# ---- beeline tables: the headers examples/firmware generates with it, compiled in and
# compared with the tables generated in memory from the same rig; and its bad options.
if(TARGET beeline_fw_host_tools)
  add_executable(beeline_tables_check tables_check.cpp)
  add_dependencies(beeline_tables_check beeline_fw_host_tools)
  target_include_directories(beeline_tables_check PRIVATE ${PROJECT_BINARY_DIR}/examples/firmware/tables)
  target_link_libraries(beeline_tables_check PRIVATE beeline::beeline yaml-cpp nlohmann_json::nlohmann_json
                        tinyxml2::tinyxml2)
  target_compile_features(beeline_tables_check PRIVATE cxx_std_17)
  target_compile_options(beeline_tables_check PRIVATE ${BEELINE_WARNINGS})
  add_test(NAME cli_tables_read_back COMMAND beeline_tables_check ${PROJECT_SOURCE_DIR}/examples/rigs/mcu_320x240.yaml)
  set(_tw ${_w}/tables)
  file(MAKE_DIRECTORY ${_tw})
  set(_mcu_rig ${PROJECT_SOURCE_DIR}/examples/rigs/mcu_320x240.yaml)
  cli_run(tables_half 0 ARGS tables ${_mcu_rig} -o ${_tw}/half.hpp --scale half --name t_half --max-taps-per-axis 2
          STDOUT_LINES 1 STDERR_LINES 0)
  function(cli_bad_tables name)
    cli_run(bad_tables_${name} 2 ARGS tables ${ARGN} STDERR_LINES 1 STDOUT_LINES 0 NO_FILES ${_tw}/bad.hpp)
  endfunction()
  cli_bad_tables(no_output ${_mcu_rig})
  cli_bad_tables(rig_missing ${_tw}/none.yaml -o ${_tw}/bad.hpp)
  cli_bad_tables(rig_not_yaml ${CMAKE_CURRENT_SOURCE_DIR}/pfm_check.cpp -o ${_tw}/bad.hpp)
  cli_bad_tables(scale ${_mcu_rig} -o ${_tw}/bad.hpp --scale third)
  cli_bad_tables(name ${_mcu_rig} -o ${_tw}/bad.hpp --name 9lives)
  cli_bad_tables(max_taps ${_mcu_rig} -o ${_tw}/bad.hpp --max-taps-per-axis 3)
  cli_bad_tables(folder_missing ${_mcu_rig} -o ${_tw}/none/bad.hpp)
endif()
