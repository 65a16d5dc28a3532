add_executable(ibvs_paper_sim main.cpp)
target_link_libraries(ibvs_paper_sim PRIVATE ibvs::ibvs ibvs_warnings)
find_package(Threads REQUIRED)
target_link_libraries(ibvs_paper_sim PRIVATE Threads::Threads)
if(IBVS_INSTALL)
  install(TARGETS ibvs_paper_sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(IBVS_BUILD_TESTS)
  # The program's contract as tests: bad options are named, and no gnuplot means a loud failure.
  add_test(NAME paper_sim.bad_option COMMAND ibvs_paper_sim --inversion sideways)
  set_tests_properties(paper_sim.bad_option PROPERTIES
    PASS_REGULAR_EXPRESSION "--inversion: expected factored or joint, got 'sideways'")
  add_test(NAME paper_sim.no_gnuplot
    COMMAND ${CMAKE_COMMAND} -E env PATH=/nonexistent
            $<TARGET_FILE:ibvs_paper_sim> --duration 1 --out ${CMAKE_CURRENT_BINARY_DIR}/no_gnuplot)
  set_tests_properties(paper_sim.no_gnuplot PROPERTIES PASS_REGULAR_EXPRESSION "gnuplot not found on PATH")
  add_test(NAME paper_sim.csv_only
    COMMAND ibvs_paper_sim --duration 2 --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/csv_only)
  set_tests_properties(paper_sim.csv_only PROPERTIES PASS_REGULAR_EXPRESSION "time to 1% of the initial error")
  # The demo's parking run parks on the true pose (1 cm, 1°, dots 10 px inside).
  add_test(NAME paper_sim.park
    COMMAND ibvs_paper_sim --law park --duration 30 --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/park)
  set_tests_properties(paper_sim.park PROPERTIES PASS_REGULAR_EXPRESSION "result: PARKED")
  add_test(NAME paper_sim.bad_law COMMAND ibvs_paper_sim --law sideways)
  set_tests_properties(paper_sim.bad_law PROPERTIES
    PASS_REGULAR_EXPRESSION "--law: expected ibvs or park, got 'sideways'")
endif()
