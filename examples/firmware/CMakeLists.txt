# The Cortex-M firmware (see main_mcu.cpp, frame_core.hpp) and its host side.
#
# Two ways in:
#  - the host build (examples/CMakeLists.txt, when the CLI has `tables`):
#    the host tools the firmware needs, target beeline_fw_host_tools: the
#    generated tables headers (beeline tables, reference and half scale), the
#    test frames (beeline_fw_frames) and the host twins (beeline_fw_host_*);
#  - a Cortex-M build (cmake/toolchains/arm-none-eabi-cortex-m7.cmake or
#    -m4f, presets mcu-m7 and mcu-m4; BEELINE_BUILD_FIRMWARE): first the host
#    tools, as an external project configured for the host in
#    BEELINE_FW_HOST_DIR, then the firmware images, and the tests that run
#    them under qemu-system-arm and compare with the host twins.
set(_fw_src ${CMAKE_CURRENT_SOURCE_DIR})
set(BEELINE_FW_FRAME_COUNT 8 CACHE STRING "Test frames rendered for the firmware checks")
# The two configurations: the reference (the rig's Table 1 sizes) and half scale.
set(_fw_configs ref half)
set(_fw_scale_ref full)
set(_fw_scale_half half)
set(BEELINE_FW_RIG ${PROJECT_SOURCE_DIR}/examples/rigs/mcu_320x240.yaml CACHE FILEPATH
    "Rig of the firmware's tables and test frames (its cameras' resolution is the raw frame size)")
set(_fw_rig ${BEELINE_FW_RIG})
# The warnings the firmware's code paths are held to (both sides): no double
# precision anywhere, every unsuffixed literal single precision.
set(_fw_float_flags -Wdouble-promotion -Wfloat-conversion -fsingle-precision-constant -ffp-contract=off)

if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  # ---------------------------------------------------------------- host side
  set(_tables_dir ${CMAKE_CURRENT_BINARY_DIR}/tables)
  file(MAKE_DIRECTORY ${_tables_dir})
  set(_all "")
  foreach(cfg IN LISTS _fw_configs)
    set(_hdr ${_tables_dir}/fw_${cfg}.hpp)
    add_custom_command(OUTPUT ${_hdr}
      COMMAND $<TARGET_FILE:beeline_cli> tables ${_fw_rig} -o ${_hdr} --name fw_${cfg} --scale ${_fw_scale_${cfg}}
      DEPENDS beeline_cli ${_fw_rig}
      COMMENT "beeline tables: fw_${cfg}.hpp"
      VERBATIM)
    add_executable(beeline_fw_host_${cfg} main_host.cpp ${_hdr})
    target_link_libraries(beeline_fw_host_${cfg} PRIVATE beeline::beeline)
    target_include_directories(beeline_fw_host_${cfg} PRIVATE ${_tables_dir} ${_fw_src})
    target_compile_definitions(beeline_fw_host_${cfg} PRIVATE BEELINE_FORCE_SCALAR
      "BEELINE_FW_TABLES=\"fw_${cfg}.hpp\"" BEELINE_FW_NS=fw_${cfg})
    target_compile_options(beeline_fw_host_${cfg} PRIVATE ${BEELINE_WARNINGS} ${_fw_float_flags}
      -fno-exceptions -fno-rtti)
    list(APPEND _all beeline_fw_host_${cfg})
  endforeach()
  find_package(yaml-cpp REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(tinyxml2 REQUIRED)
  add_executable(beeline_fw_frames make_frames.cpp)
  # The frames' size and camera model come from the rig file (io/calibration.hpp).
  target_link_libraries(beeline_fw_frames PRIVATE beeline::beeline yaml-cpp nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
  target_compile_options(beeline_fw_frames PRIVATE ${BEELINE_WARNINGS})
  set(_frames ${CMAKE_CURRENT_BINARY_DIR}/frames.bin)
  add_custom_command(OUTPUT ${_frames}
    COMMAND beeline_fw_frames ${_frames} ${BEELINE_FW_FRAME_COUNT} ${_fw_rig}
    DEPENDS beeline_fw_frames ${_fw_rig}
    COMMENT "beeline_fw_frames: ${BEELINE_FW_FRAME_COUNT} test pairs"
    VERBATIM)
  add_custom_target(beeline_fw_host_tools ALL DEPENDS ${_all} ${_frames})
  if(BEELINE_BUILD_TESTS)
    foreach(cfg IN LISTS _fw_configs)
      add_test(NAME fw_host_${cfg}_runs COMMAND beeline_fw_host_${cfg} ${_frames}
        ${CMAKE_CURRENT_BINARY_DIR}/host_${cfg}.txt)
    endforeach()
  endif()
  return()
endif()

# ---------------------------------------------------------------- Cortex-M side
include(ExternalProject)
set(BEELINE_FW_HOST_DIR ${CMAKE_BINARY_DIR}/host-tools CACHE PATH
    "Build folder of the host tools (the tables, frames and host twins); may be shared by the mcu-* builds")
set(BEELINE_FW_QEMU qemu-system-arm CACHE STRING "qemu-system-arm")
# BEELINE_FW_HOST_BUILD: an existing host build of this source tree (e.g.
# build/host of the test preset, which builds the same host tools) is used
# as it is, without configuring it again: CI saves building the CLI twice.
set(BEELINE_FW_HOST_BUILD "" CACHE PATH "Existing host build folder to take the host tools from (empty: build them in BEELINE_FW_HOST_DIR)")
if(BEELINE_FW_HOST_BUILD)
  if(NOT EXISTS ${BEELINE_FW_HOST_BUILD}/CMakeCache.txt)
    message(FATAL_ERROR "BEELINE_FW_HOST_BUILD=${BEELINE_FW_HOST_BUILD} is not a configured build folder")
  endif()
  set(_host_bin ${BEELINE_FW_HOST_BUILD})
  set(_host_configure CONFIGURE_COMMAND "")
else()
  set(_host_bin ${BEELINE_FW_HOST_DIR})
  set(_host_configure
      CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DBEELINE_BUILD_TESTS=OFF -DBEELINE_BUILD_PORTS=OFF
                 -DBEELINE_BUILD_FIRMWARE=OFF -DBEELINE_DATA_DIR=
                 -DBEELINE_FW_FRAME_COUNT=${BEELINE_FW_FRAME_COUNT} -DBEELINE_FW_RIG=${BEELINE_FW_RIG})
endif()
set(_host ${_host_bin}/examples/firmware)
ExternalProject_Add(beeline_fw_host
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${_host_bin}
  ${_host_configure}
  BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target beeline_fw_host_tools -j 2
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON
  BUILD_BYPRODUCTS ${_host}/tables/fw_ref.hpp ${_host}/tables/fw_half.hpp ${_host}/frames.bin
  USES_TERMINAL_BUILD ON)

set(_fw_cpu ${BEELINE_FW_CPU})      # m7 or m4f, from the toolchain file
set(_fw_board ${BEELINE_FW_BOARD})  # mps2-an500 or mps2-an386
separate_arguments(_mcu_flags UNIX_COMMAND "${BEELINE_MCU_FLAGS}")
# The firmware's layouts: stream (row rings; the default), pipeline
# (beeline::Pipeline's five full images, for the memory comparison) and
# scalar (stream with the scalar matcher instead of the DSP backend).
set(_fw_images "")
foreach(cfg IN LISTS _fw_configs)
  foreach(layout IN ITEMS stream pipeline scalar)
    if(NOT layout STREQUAL "stream" AND NOT cfg STREQUAL "ref")
      continue()
    endif()
    set(_name beeline_fw_${_fw_cpu}_${cfg})
    if(NOT layout STREQUAL "stream")
      set(_name ${_name}_${layout})
    endif()
    add_executable(${_name} main_mcu.cpp startup.cpp)
    set_target_properties(${_name} PROPERTIES SUFFIX .elf)
    add_dependencies(${_name} beeline_fw_host)
    target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/include ${_host}/tables ${_fw_src})
    target_compile_definitions(${_name} PRIVATE "BEELINE_FW_TABLES=\"fw_${cfg}.hpp\"" BEELINE_FW_NS=fw_${cfg}
      BEELINE_FW_LAYOUT_PIPELINE=$<STREQUAL:${layout},pipeline>
      # scalar: the stream layout with the scalar matcher, for the instruction counts' comparison
      $<$<STREQUAL:${layout},scalar>:BEELINE_FORCE_SCALAR>)
    target_compile_features(${_name} PRIVATE cxx_std_17)
    target_compile_options(${_name} PRIVATE ${BEELINE_WARNINGS} ${_fw_float_flags}
      -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit
      -ffunction-sections -fdata-sections)
    target_link_options(${_name} PRIVATE ${_mcu_flags} -nostartfiles --specs=nano.specs
      -T ${_fw_src}/mps2.ld -Wl,--gc-sections -Wl,-Map=$<TARGET_FILE_DIR:${_name}>/${_name}.map
      -Wl,--print-memory-usage)
    target_link_libraries(${_name} PRIVATE m)
    set_property(TARGET ${_name} APPEND PROPERTY LINK_DEPENDS ${_fw_src}/mps2.ld)
    list(APPEND _fw_images ${_name})

    set(_elf $<TARGET_FILE:${_name}>)
    set(_twin ${_host}/beeline_fw_host_${cfg})
    # Bit identity: the image under qemu-system-arm against the host twin, on the same frames.
    add_test(NAME fw.${_fw_cpu}.${cfg}_${layout}.matches_host
      COMMAND ${CMAKE_COMMAND} -DQEMU=${BEELINE_FW_QEMU} -DBOARD=${_fw_board} -DELF=${_elf} -DTWIN=${_twin}
        -DFRAMES=${_host}/frames.bin -DWORK=${CMAKE_CURRENT_BINARY_DIR}/run_${_name}
        -P ${_fw_src}/compare.cmake)
    set_tests_properties(fw.${_fw_cpu}.${cfg}_${layout}.matches_host PROPERTIES TIMEOUT 600)
    # The memory rules: nothing of the heap, exceptions or RTTI linked, no
    # double-precision code, and the budgets.
    set(_work_limit 524288)
    add_test(NAME fw.${_fw_cpu}.${cfg}_${layout}.memory
      COMMAND ${CMAKE_COMMAND} -DELF=${_elf} -DMAP=$<TARGET_FILE_DIR:${_name}>/${_name}.map
        -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} -DSIZE=arm-none-eabi-size -DWORK_RAM_LIMIT=${_work_limit}
        -P ${_fw_src}/check_memory.cmake)
  endforeach()
endforeach()

# The memory check must see a violation: an image with malloc, operator new
# and double arithmetic has to fail it.
add_executable(beeline_fw_${_fw_cpu}_forbidden_probe forbidden_probe.cpp startup.cpp)
set_target_properties(beeline_fw_${_fw_cpu}_forbidden_probe PROPERTIES SUFFIX .elf)
target_include_directories(beeline_fw_${_fw_cpu}_forbidden_probe PRIVATE ${_fw_src})
target_compile_options(beeline_fw_${_fw_cpu}_forbidden_probe PRIVATE -fno-exceptions -fno-rtti -O1)
target_link_options(beeline_fw_${_fw_cpu}_forbidden_probe PRIVATE ${_mcu_flags} -nostartfiles --specs=nano.specs --specs=nosys.specs
  -T ${_fw_src}/mps2.ld -Wl,--gc-sections -Wl,-Map=$<TARGET_FILE_DIR:beeline_fw_${_fw_cpu}_forbidden_probe>/probe.map)
add_test(NAME fw.${_fw_cpu}.memory_check_catches
  COMMAND ${CMAKE_COMMAND} -DELF=$<TARGET_FILE:beeline_fw_${_fw_cpu}_forbidden_probe>
    -DMAP=$<TARGET_FILE_DIR:beeline_fw_${_fw_cpu}_forbidden_probe>/probe.map
    -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} -DSIZE=arm-none-eabi-size -DWORK_RAM_LIMIT=524288
    -P ${_fw_src}/check_memory.cmake)
set_tests_properties(fw.${_fw_cpu}.memory_check_catches PROPERTIES
  PASS_REGULAR_EXPRESSION "memory rules broken.*symbol _Znwj.*symbol malloc.*new_op.o.*double-precision code in _Z15beeline_fw_mainv.*\\.data [0-9]+ B over 16 KiB")

# The matcher's DSP backend against the scalar code, on the target itself.
add_executable(beeline_fw_${_fw_cpu}_sad_dsp_check sad_dsp_check.cpp startup.cpp)
set_target_properties(beeline_fw_${_fw_cpu}_sad_dsp_check PROPERTIES SUFFIX .elf)
target_include_directories(beeline_fw_${_fw_cpu}_sad_dsp_check PRIVATE ${PROJECT_SOURCE_DIR}/include ${_fw_src})
target_compile_features(beeline_fw_${_fw_cpu}_sad_dsp_check PRIVATE cxx_std_17)
target_compile_options(beeline_fw_${_fw_cpu}_sad_dsp_check PRIVATE ${BEELINE_WARNINGS} ${_fw_float_flags}
  -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections -fdata-sections)
target_link_options(beeline_fw_${_fw_cpu}_sad_dsp_check PRIVATE ${_mcu_flags} -nostartfiles --specs=nano.specs
  -T ${_fw_src}/mps2.ld -Wl,--gc-sections)
add_test(NAME fw.${_fw_cpu}.sad_dsp_bitexact
  COMMAND ${BEELINE_FW_QEMU} -M ${_fw_board} -nographic -monitor none -serial null
    -semihosting-config enable=on,target=native,arg=check -kernel $<TARGET_FILE:beeline_fw_${_fw_cpu}_sad_dsp_check>)
set_tests_properties(fw.${_fw_cpu}.sad_dsp_bitexact PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION "cases, failures [0-9]+ 0 ")
