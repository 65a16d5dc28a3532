# Statically linked programs run on any BeagleBone Black image whatever its glibc.
if(IBVS_STATIC_PROGRAMS)
  add_link_options(-static)
endif()

add_executable(ibvs_quickstart quickstart.cpp)
target_link_libraries(ibvs_quickstart PRIVATE ibvs::ibvs ibvs_warnings)

# Larger programs live in their own folders.
foreach(program paper_sim tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${program}/CMakeLists.txt)
    add_subdirectory(${program})
  endif()
endforeach()

if(IBVS_INSTALL)
  install(TARGETS ibvs_quickstart RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
