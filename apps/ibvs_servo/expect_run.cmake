# Runs a program and checks its exit status and output (ctest can check only one of the two).
#   cmake -DCOMMAND="prog|arg|arg" -DEXPECT_EXIT=N [-DEXPECT_OUTPUT=regex] [-DTERM_AFTER=seconds]
#         -P expect_run.cmake
# COMMAND's words are separated by '|'. With TERM_AFTER the program runs in the background and
# gets SIGTERM after that many seconds (the way systemd stops it).
string(REPLACE "|" ";" command "${COMMAND}")
if(DEFINED TERM_AFTER)
  list(JOIN command " " line)
  execute_process(COMMAND sh -c "${line} & pid=$!; sleep ${TERM_AFTER}; kill -TERM $pid; wait $pid"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
else()
  execute_process(COMMAND ${command} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
endif()
message("${out}${err}")
if(NOT "${rc}" STREQUAL "${EXPECT_EXIT}")
  message(FATAL_ERROR "exit status ${rc}, expected ${EXPECT_EXIT}")
endif()
if(DEFINED EXPECT_OUTPUT AND NOT "${out}${err}" MATCHES "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "the output does not match '${EXPECT_OUTPUT}'")
endif()
