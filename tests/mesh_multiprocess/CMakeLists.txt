# Cross-process mesh test: real processes on a private domain, the launcher and `pivot status`.
add_executable(pivot_probe pivot_probe.cc)
target_link_libraries(pivot_probe PRIVATE pivot_mesh)
pivot_strict(pivot_probe)

pivot_test(mesh_multiprocess_test SOURCES mesh_multiprocess_test.cc
  LIBS pivot_test_support nlohmann_json::nlohmann_json LABELS multiprocess TIMEOUT 300)
add_dependencies(mesh_multiprocess_test pivot pivot_probe)
