# The simulator gateway across processes (issue "HRP-2 model ... Bullet simulator gateway").
pivot_test(sim_gateway_test SOURCES sim_gateway_test.cc LIBS pivot_test_support nlohmann_json::nlohmann_json LABELS multiprocess TIMEOUT 600)
add_dependencies(sim_gateway_test hrp2_gateway hold_commander)
