# operator_console (issue 9): Foxglove WebSocket bridge + browser console on one port.
# Boost.Beast/Asio (Debian libboost-dev, header-only) carry WebSocket and HTTP.
find_package(Boost 1.74 QUIET)
if(NOT Boost_FOUND)
  message(WARNING "gateway/console: Boost (libboost-dev) not found; operator_console is not built. "
                  "Run deploy/install_deps.sh.")
  return()
endif()

add_library(pivot_console STATIC src/protocol.cc src/command_codec.cc src/robot_view.cc src/server.cc)
target_include_directories(pivot_console PUBLIC include)
target_link_libraries(pivot_console PUBLIC pivot_mesh pivot_idl pivot_idl_codec pivot_bag pivot_robot_model
  nlohmann_json::nlohmann_json PRIVATE Boost::headers spdlog::spdlog Threads::Threads)
target_compile_definitions(pivot_console PRIVATE
  PIVOT_CONSOLE_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web" BOOST_BEAST_USE_STD_STRING_VIEW)
pivot_strict(pivot_console)

add_executable(operator_console src/operator_console_main.cc)
target_link_libraries(operator_console PRIVATE pivot_console CLI11::CLI11 spdlog::spdlog)
pivot_strict(operator_console)

pivot_test(console_unit_test SOURCES test/console_unit_test.cc LIBS pivot_console)
pivot_test(console_server_test SOURCES test/console_server_test.cc
  LIBS pivot_console Boost::headers LABELS multiprocess TIMEOUT 120)
target_compile_definitions(console_server_test PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)

# Benchmark (not a test): per-sample costs on the I/O thread; figures in docs/PERFORMANCE.md.
add_executable(bench_console bench/bench_console.cc)
target_link_libraries(bench_console PRIVATE pivot_console benchmark::benchmark)
pivot_strict(bench_console)
