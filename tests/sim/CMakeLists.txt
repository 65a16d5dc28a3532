ibvs_add_test_binary(ibvs_sim_tests
  simulation_test.cpp
)
