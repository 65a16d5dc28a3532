# Runs a program and checks its exit status and output (ctest can check only one of the two).
#   cmake -DCOMMAND="prog|arg|arg" -DEXPECT_EXIT=N [-DEXPECT_OUTPUT=regex]
#         [-DPIPE_TO="head -n 2"] -P expect_run.cmake
# COMMAND's words are separated by '|'. With PIPE_TO its stdout goes into that command (which may
# close it early); the exit status is still the program's, and its stderr is what is checked.
# (Signals are injected by the fault suite, tests/servo_faults_test.cpp.)
string(REPLACE "|" ";" command "${COMMAND}")
if(DEFINED PIPE_TO)
  list(JOIN command " " line)
  execute_process(COMMAND bash -c "set -o pipefail; ${line} | ${PIPE_TO} > /dev/null; echo \"exit \${PIPESTATUS[0]}\" >&2"
                  RESULT_VARIABLE pipe_rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REGEX MATCH "exit ([0-9]+)" _ "${err}")
  set(rc "${CMAKE_MATCH_1}")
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
