# pivot_mesh: the runtime every process links (participant from XML profiles, typed and raw
# topics, lifecycle, heartbeat, signals, logging).
add_library(pivot_mesh SHARED
  src/domain.cc src/profiles.cc src/node.cc src/loop_stats.cc src/service.cc src/health_monitor.cc src/topic_watcher.cc
  src/thread_priority.cc)
target_include_directories(pivot_mesh PUBLIC include)
target_link_libraries(pivot_mesh
  PUBLIC pivot_idl fastrtps fastcdr CLI11::CLI11 spdlog::spdlog Threads::Threads
  PRIVATE tinyxml2::tinyxml2)
target_compile_definitions(pivot_mesh PRIVATE PIVOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
pivot_strict(pivot_mesh)

pivot_test(mesh_unit_test SOURCES test/mesh_unit_test.cc LIBS pivot_mesh LABELS unit)

# Benchmark (not a test): two-process round trip; figures in docs/PERFORMANCE.md.
add_executable(bench_mesh_roundtrip bench/bench_mesh_roundtrip.cc)
target_link_libraries(bench_mesh_roundtrip PRIVATE pivot_mesh)
pivot_strict(bench_mesh_roundtrip)

# Benchmark (not a test): how long the machine keeps a spinning SCHED_FIFO thread off each CPU.
add_executable(bench_thread_stalls bench/bench_thread_stalls.cc)
target_link_libraries(bench_thread_stalls PRIVATE pivot_mesh)
pivot_strict(bench_thread_stalls)
