# pivot_mcap: MCAP (https://mcap.dev/spec) writer, reader and recovery, written from the spec.
add_library(pivot_mcap STATIC
  src/crc32.cc
  src/records.cc
  src/writer.cc
  src/reader.cc
  src/recover.cc)
target_include_directories(pivot_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
pivot_strict(pivot_mcap)

pivot_test(mcap_roundtrip SOURCES test/roundtrip_test.cc LIBS pivot_mcap TIMEOUT 60)
pivot_test(mcap_robustness SOURCES test/robustness_test.cc LIBS pivot_mcap TIMEOUT 120)
pivot_test(mcap_crash SOURCES test/crash_test.cc LIBS pivot_mcap TIMEOUT 60)
pivot_test(mcap_writer_alloc SOURCES test/alloc_test.cc LIBS pivot_mcap pivot_allocation_counter TIMEOUT 60)

add_executable(bench_mcap bench/bench_mcap.cc)
target_link_libraries(bench_mcap PRIVATE pivot_mcap benchmark::benchmark Threads::Threads)
pivot_strict(bench_mcap)
# The robustness test also builds files by hand with the internal encoder.
target_include_directories(mcap_robustness PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
