# Deployment tests (issue 8; DDS domains 80-89, tests/README.md): the mesh on three "hosts"
# made of network namespaces with the Discovery Server profile, and DDS Security.
# They need root (ip netns) and fastdds-tools / openssl; without them they are skipped.
add_library(pivot_deployment_test_support STATIC deployment_support.cc)
target_link_libraries(pivot_deployment_test_support PUBLIC pivot_test_support nlohmann_json::nlohmann_json)
pivot_strict(pivot_deployment_test_support)

# One CTest entry per case (the goal case is the long one: a lockstep goal of about a minute).
add_executable(deployment_netns_test netns_test.cc)
target_link_libraries(deployment_netns_test PRIVATE pivot_deployment_test_support GTest::gtest GTest::gtest_main
  Threads::Threads)
pivot_strict(deployment_netns_test)
foreach(case GoalAcrossThreeHostsThroughDiscoveryServer DiscoveryOnlyThroughTheServer UnicastPeersAcrossHosts
             RemoteOperatorOverTcp RemoteOperatorGoalOverTcpSucceeds)
  add_test(NAME deployment_netns_${case}
           COMMAND deployment_netns_test --gtest_color=no --gtest_filter=DeploymentNetnsTest.${case})
  set_tests_properties(deployment_netns_${case} PROPERTIES TIMEOUT 300 LABELS "multiprocess;deployment"
    ENVIRONMENT "PIVOT_SOURCE_DIR=${CMAKE_SOURCE_DIR};PIVOT_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
endforeach()
add_dependencies(deployment_netns_test hrp2_gateway pivot_control_service operator_gateway pivot)
if(TARGET pivot_estimator)
  add_dependencies(deployment_netns_test pivot_estimator)
endif()

pivot_test(deployment_security_test SOURCES security_test.cc LIBS pivot_deployment_test_support
           LABELS "multiprocess;deployment" TIMEOUT 600)
add_dependencies(deployment_security_test hrp2_gateway pivot_control_service operator_gateway pivot)
if(TARGET pivot_estimator)
  add_dependencies(deployment_security_test pivot_estimator)
endif()

pivot_test(deployment_profiles_test SOURCES profiles_test.cc
           LIBS pivot_deployment_test_support pivot_mesh pivot_launch tinyxml2::tinyxml2 LABELS deployment TIMEOUT 120)
add_dependencies(deployment_profiles_test pivot)

# Benchmark (not a CTest test): goal-accept latency with and without DDS Security.
#   build-*/bin/bench_secure_goal_accept
add_executable(bench_secure_goal_accept bench/bench_secure_goal_accept.cc)
target_link_libraries(bench_secure_goal_accept PRIVATE pivot_operator_idl pivot_mesh pivot_test_support
  benchmark::benchmark)
target_compile_definitions(bench_secure_goal_accept PRIVATE PIVOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
pivot_strict(bench_secure_goal_accept)
add_dependencies(bench_secure_goal_accept operator_gateway)
