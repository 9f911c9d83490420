# pivot_plot: figures (paper Figs. 8-11) of an MCAP recording, drawn by gnuplot.
add_library(pivot_plot STATIC
  src/recording.cc
  src/plot.cc
  src/snapshot.cc)
target_include_directories(pivot_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pivot_plot PUBLIC pivot_mcap pivot_idl_codec pivot_control pivot_robot_model
  Eigen3::Eigen nlohmann_json::nlohmann_json)
pivot_strict(pivot_plot)

pivot_test(plot_test SOURCES test/plot_test.cc
  LIBS pivot_plot LABELS plot TIMEOUT 60)
