# pivot_estimator across processes (domains 50-55): a synthetic pivot run published on DDS by
# estimator_synth_publisher, the real pivot_estimator subscribed.
add_executable(estimator_synth_publisher synth_pivot_publisher.cc)
target_link_libraries(estimator_synth_publisher PRIVATE pivot_estimator_synth pivot_estimator_idl pivot_mesh)
pivot_strict(estimator_synth_publisher)

pivot_test(estimator_process_test
  SOURCES estimator_process_test.cc
  LIBS pivot_test_support pivot_estimator_synth pivot_mesh
  LABELS multiprocess TIMEOUT 180)
add_dependencies(estimator_process_test pivot_estimator estimator_synth_publisher)
# The replay test uses `pivot record` / `pivot replay` (gateway/pivot_cli, added before tests/).
if(TARGET pivot)
  add_dependencies(estimator_process_test pivot)
endif()
