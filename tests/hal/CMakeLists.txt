# Hardware layer and the loop: protocol, serial over a real pseudo-terminal, V4L2 error paths,
# the simulated motor controller, one servo period.
ibvs_add_test_binary(ibvs_hal_tests
  protocol_test.cpp
  serial_test.cpp
  v4l2_test.cpp
  servo_step_test.cpp
)
# The fake V4L2 capture device (fake_v4l2.cpp): a shared library that answers for one device
# path, linked into the streaming test and preloaded into ibvs_servo by the fault suite. Native
# builds only: the emulated run adds nothing to what it checks.
if(NOT CMAKE_CROSSCOMPILING)
  add_library(ibvs_fake_v4l2 SHARED fake_v4l2.cpp)
  target_link_libraries(ibvs_fake_v4l2 PRIVATE ibvs_warnings ${CMAKE_DL_LIBS})
  target_compile_features(ibvs_fake_v4l2 PRIVATE cxx_std_20)
  ibvs_add_test_binary(ibvs_v4l2_stream_tests v4l2_stream_test.cpp)
  target_link_libraries(ibvs_v4l2_stream_tests PRIVATE ibvs_fake_v4l2)
endif()

# In the fault suite too (label faults): a peer that stops reading. A pseudo-terminal cannot say
# what it holds unsent, so this is shown on a port that can, as a UART can.
add_test(NAME faults.stalled_peer_gets_no_stale_commands
         COMMAND ibvs_hal_tests --gtest_filter=ProtocolWheelDriver.AStalledPeer*)
set_tests_properties(faults.stalled_peer_gets_no_stale_commands PROPERTIES LABELS faults)

# libFuzzer target for the protocol decoder: clang only, opt-in (scripts/fuzz turns it on).
option(IBVS_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
if(IBVS_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IBVS_BUILD_FUZZERS needs clang (libFuzzer); CMAKE_CXX_COMPILER is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_executable(ibvs_fuzz_decoder fuzz_decoder.cpp)
  target_link_libraries(ibvs_fuzz_decoder PRIVATE ibvs::ibvs ibvs_warnings)
  target_compile_options(ibvs_fuzz_decoder PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(ibvs_fuzz_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
  # A short smoke run under ctest; scripts/fuzz runs it for a set time.
  add_test(NAME hal_fuzz_decoder_smoke COMMAND ibvs_fuzz_decoder -runs=200000 -seed=1)
endif()
