# Shared helpers for the project's own targets.
#
# pivot_strict(target): project code is built with warnings as errors; third-party and
# generated code is not (generated IDL code is compiled by the pivot_idl target only).
function(pivot_strict target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Werror)
endfunction()

# pivot_test(name SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s])
# One GoogleTest executable registered with CTest as a single test, so the CTest summary
# counts executables and the gtest output counts cases.
function(pivot_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main Threads::Threads)
  pivot_strict(${name})
  add_test(NAME ${name} COMMAND ${name} --gtest_color=no)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "PIVOT_SOURCE_DIR=${CMAKE_SOURCE_DIR};PIVOT_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# pivot_add_subfolders(): every sub-folder with a CMakeLists.txt is one library or
# executable; adding a folder is enough to add it to the build. Folders listed (relative to
# the source root, e.g. "services/mcap") in the cache variable PIVOT_SKIP are left out, for
# building part of the tree while another part is being written.
set(PIVOT_SKIP "" CACHE STRING "folders to leave out of the build (semicolon list)")
macro(pivot_add_subfolders)
  file(GLOB _pivot_children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _pivot_children)
  foreach(_pivot_child IN LISTS _pivot_children)
    file(RELATIVE_PATH _pivot_rel ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/${_pivot_child})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_pivot_child}/CMakeLists.txt
       AND NOT _pivot_rel IN_LIST PIVOT_SKIP)
      add_subdirectory(${_pivot_child})
    endif()
  endforeach()
endmacro()
