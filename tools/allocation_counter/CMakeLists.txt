# Counts heap allocations by interposing malloc for the whole executable it is linked into:
# for skein-bench and skein_allocation_tests only, never for a program that flies.
add_library(skein_allocation_counter OBJECT allocation_counter.cpp)
target_include_directories(skein_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
