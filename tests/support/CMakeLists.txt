# Support code for cross-process tests (real processes, captured output, deadlines).
add_library(pivot_test_support STATIC subprocess.cc)
target_include_directories(pivot_test_support PUBLIC include)
pivot_strict(pivot_test_support)

# Replaces operator new/delete of the executable that links it (allocation-free contracts).
add_library(pivot_allocation_counter STATIC allocation_counter.cc)
target_include_directories(pivot_allocation_counter PUBLIC include)
pivot_strict(pivot_allocation_counter)
