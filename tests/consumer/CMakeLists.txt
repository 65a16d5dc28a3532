# A project outside the tree uses ibvs the two documented ways; run_consumer.cmake builds it
# against an installed copy (find_package) and against the source tree (add_subdirectory).
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND} -DMODE=find_package -DIBVS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DIBVS_BINARY_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package
          -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
add_test(NAME consumer_add_subdirectory
  COMMAND ${CMAKE_COMMAND} -DMODE=add_subdirectory -DIBVS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DIBVS_BINARY_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/add_subdirectory
          -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer_find_package consumer_add_subdirectory PROPERTIES TIMEOUT 300)
