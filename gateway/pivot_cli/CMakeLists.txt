# The `pivot` command line tool.
add_executable(pivot main.cc cmd_status.cc cmd_topics.cc cmd_launch.cc cmd_echo.cc cmd_record.cc cmd_bag.cc cmd_plot.cc cmd_scenario.cc cmd_move.cc)
target_link_libraries(pivot PRIVATE pivot_mesh pivot_launch pivot_bag pivot_plot pivot_scenario pivot_idl nlohmann_json::nlohmann_json pivot_operator_idl)
pivot_strict(pivot)
