# Interop check: files written by pivot_mcap open in @mcap/core (not written here) and decode
# with @foxglove/omgidl-serialization. Needs node and npm (Debian: nodejs, npm); npm packages are
# installed by `npm ci` from package-lock.json on first run.
add_executable(mcap_interop_write write_interop.cc)
target_link_libraries(mcap_interop_write PRIVATE pivot_mcap pivot_idl pivot_idl_text
  nlohmann_json::nlohmann_json)
pivot_strict(mcap_interop_write)

add_executable(mcap_interop_read read_interop.cc)
target_link_libraries(mcap_interop_read PRIVATE pivot_mcap pivot_idl)
pivot_strict(mcap_interop_read)

add_test(NAME mcap_interop_node
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_interop.sh $<TARGET_FILE:mcap_interop_write>
          $<TARGET_FILE:mcap_interop_read> ${CMAKE_SOURCE_DIR}/idl/robot.idl
          ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/interop_out)
set_tests_properties(mcap_interop_node PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77
  LABELS "interop")
