# Record / replay / recover across real processes (issue "Record and replay").
pivot_test(record_replay_test SOURCES record_replay_test.cc
  LIBS pivot_test_support pivot_mcap pivot_idl_codec pivot_mesh nlohmann_json::nlohmann_json LABELS multiprocess TIMEOUT 400)
add_dependencies(record_replay_test pivot pivot_probe hrp2_gateway pivot_control_service)
if(TARGET pivot_estimator)
  add_dependencies(record_replay_test pivot_estimator)  # the live mesh scene
endif()
# Replay timing is measured: run it alone, not next to other tests on the two cores.
set_tests_properties(record_replay_test PROPERTIES RUN_SERIAL TRUE)
