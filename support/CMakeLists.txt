# What tests, benchmarks and tools share: the wall scene (a header) and the heap counter.
add_library(ibvs_support INTERFACE)
target_include_directories(ibvs_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ibvs_support INTERFACE ibvs::ibvs)

# Counting heap allocations: operator new and, with glibc, the malloc family of the whole binary.
# An OBJECT library, so that the replacements are linked into every binary that links it.
add_library(ibvs_heap_counter OBJECT heap_counter.cpp)
target_link_libraries(ibvs_heap_counter PUBLIC ibvs_support PRIVATE ibvs_warnings)
target_compile_features(ibvs_heap_counter PRIVATE cxx_std_20)
