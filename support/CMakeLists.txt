# Counting heap allocations: operator new and, with glibc, the malloc family of the whole binary.
# An OBJECT library, so that the replacements are linked into every binary that links it.
add_library(ibvs_heap_counter OBJECT heap_counter.cpp)
target_include_directories(ibvs_heap_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ibvs_heap_counter PRIVATE ibvs_warnings)
target_compile_features(ibvs_heap_counter PRIVATE cxx_std_20)
