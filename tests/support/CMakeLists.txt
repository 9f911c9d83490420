# Support code for cross-process tests (real processes, captured output, deadlines).
add_library(pivot_test_support STATIC subprocess.cc temp_dir.cc)
target_include_directories(pivot_test_support PUBLIC include)
# temp_dir.cc settles each test's directories from a gtest event listener.
target_link_libraries(pivot_test_support PUBLIC GTest::gtest)
pivot_strict(pivot_test_support)

# Replaces operator new/delete of the executable that links it (allocation-free contracts).
add_library(pivot_allocation_counter STATIC allocation_counter.cc)
target_include_directories(pivot_allocation_counter PUBLIC include)
pivot_strict(pivot_allocation_counter)

# The clean-up rule of MakeTempDir, checked on a gtest program that passes and fails on purpose.
add_executable(temp_dir_probe test/temp_dir_probe.cc)
target_link_libraries(temp_dir_probe PRIVATE pivot_test_support GTest::gtest GTest::gtest_main)
pivot_test(temp_dir_test SOURCES test/temp_dir_test.cc LIBS pivot_test_support TIMEOUT 120)
add_dependencies(temp_dir_test temp_dir_probe)
