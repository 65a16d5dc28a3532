# target_reference.inc: double results from x86-64 that target_test.cpp compares the ARM build with.
ibvs_add_test_binary(ibvs_core_tests
  kinematics_test.cpp
  geometry_test.cpp
  law_test.cpp
  ibvs_law_test.cpp
  control_parts_test.cpp
  instantiation.cpp
  target_test.cpp
  stacked_interaction_test.cpp
  feature_check_test.cpp
  law_invariants_test.cpp
)
