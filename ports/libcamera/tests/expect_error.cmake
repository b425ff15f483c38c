# Runs CMD (a ;-list) and passes only if it exits non-zero and its stderr
# matches EXPECT: an error path is tested for its message and its status.
#   cmake -DCMD="prog;arg" -DEXPECT="regex" -P expect_error.cmake
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("exit status: ${rc}\nstdout:\n${out}\nstderr:\n${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a non-zero exit status")
endif()
if(NOT err MATCHES "${EXPECT}")
  message(FATAL_ERROR "stderr does not match: ${EXPECT}")
endif()
