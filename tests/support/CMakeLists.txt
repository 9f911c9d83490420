# Support code for cross-process tests (real processes, captured output, deadlines).
add_library(pivot_test_support STATIC subprocess.cc)
target_include_directories(pivot_test_support PUBLIC include)
pivot_strict(pivot_test_support)
