# pivot_launch: launch specs (YAML) and the process supervisor behind `pivot launch`.
add_library(pivot_launch STATIC src/launch_spec.cc src/launcher.cc)
target_include_directories(pivot_launch PUBLIC include)
target_link_libraries(pivot_launch PUBLIC pivot_mesh yaml-cpp)
pivot_strict(pivot_launch)

pivot_test(launch_unit_test SOURCES test/launch_unit_test.cc LIBS pivot_launch LABELS unit)
