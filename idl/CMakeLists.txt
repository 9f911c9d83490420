# Message types. fastddsgen generates C++ from every idl/*.idl into the build tree at build
# time (never committed). No -typeobject: Cyclone DDS 0.10 rejects the TYPE_INFORMATION
# parameter Fast DDS 2.9 would put into discovery, and other vendors' clients then never match.
find_program(FASTDDSGEN fastddsgen REQUIRED)

file(GLOB PIVOT_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.idl)
list(SORT PIVOT_IDL_FILES)
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(_gen_include ${_gen_dir}/pivot_idl)
file(MAKE_DIRECTORY ${_gen_include})

set(_gen_sources)
foreach(_idl IN LISTS PIVOT_IDL_FILES)
  get_filename_component(_stem ${_idl} NAME_WE)
  set(_outs ${_gen_include}/${_stem}.h ${_gen_include}/${_stem}.cxx
            ${_gen_include}/${_stem}PubSubTypes.h ${_gen_include}/${_stem}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${_outs}
    COMMAND ${FASTDDSGEN} -replace -cs -d ${_gen_include} -I ${CMAKE_CURRENT_SOURCE_DIR} ${_idl}
    DEPENDS ${_idl}
    COMMENT "fastddsgen ${_stem}.idl"
    VERBATIM)
  list(APPEND _gen_sources ${_gen_include}/${_stem}.cxx ${_gen_include}/${_stem}PubSubTypes.cxx)
endforeach()

# Generated code is not held to the project's -Werror.
add_library(pivot_idl SHARED ${_gen_sources})
target_include_directories(pivot_idl PUBLIC ${_gen_dir} ${_gen_include})
target_link_libraries(pivot_idl PUBLIC fastcdr fastrtps)

# The IDL text itself, embedded so the recorder can write omgidl schemas and the echo/bag
# tools can decode any project type without the generated code.
# file(READ) alone would leave the text as it was at the last configure when an IDL changes
# (the generated code would follow the new IDL, the schemas the old one): re-configure on edit.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PIVOT_IDL_FILES})
set(_text_cpp ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp)
set(_text "// Generated from idl/*.idl at configure time.\n#include \"pivot_idl_text/idl_text.h\"\n")
string(APPEND _text "namespace pivot::idl {\nconst std::vector<IdlFile>& IdlFiles() {\n")
string(APPEND _text "  static const std::vector<IdlFile> files = {\n")
foreach(_idl IN LISTS PIVOT_IDL_FILES)
  get_filename_component(_name ${_idl} NAME)
  file(READ ${_idl} _content)
  string(APPEND _text "    {\"${_name}\", R\"pivotidl(${_content})pivotidl\"},\n")
endforeach()
string(APPEND _text "  };\n  return files;\n}\n}  // namespace pivot::idl\n")
file(GENERATE OUTPUT ${_text_cpp} CONTENT "${_text}")
add_library(pivot_idl_text STATIC ${_text_cpp})
target_include_directories(pivot_idl_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
