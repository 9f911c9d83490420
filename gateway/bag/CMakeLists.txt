# pivot_bag: recorder and replayer of DDS traffic as MCAP, on raw endpoints and the IDL codec.
add_library(pivot_bag STATIC src/raw_types.cc src/recorder.cc src/replayer.cc)
target_include_directories(pivot_bag PUBLIC include)
target_link_libraries(pivot_bag PUBLIC pivot_mesh pivot_mcap pivot_idl_codec)
pivot_strict(pivot_bag)

# Benchmark (not a test): recorder throughput through DDS; figures in docs/PERFORMANCE.md.
add_executable(bench_recorder bench/bench_recorder.cc)
target_link_libraries(bench_recorder PRIVATE pivot_bag)
pivot_strict(bench_recorder)
