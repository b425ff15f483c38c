# Board ports (Linux): sysfs PWM servo output and libcamera capture. Each port
# has its own CMakeLists.txt; their tests are registered in the host build.
add_subdirectory(pwm)
add_subdirectory(libcamera)
