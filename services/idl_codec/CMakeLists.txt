# pivot_idl_codec: IDL parser, type registry, generic CDR codec, key hash, omgidl schema and
# CSV flattening, for tools that must handle any project type without generated code.
add_library(pivot_idl_codec STATIC
  src/types.cc
  src/parser.cc
  src/cdr.cc
  src/md5.cc
  src/key_hash.cc
  src/schema.cc
  src/csv.cc)
target_include_directories(pivot_idl_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pivot_idl_codec PUBLIC nlohmann_json::nlohmann_json PRIVATE pivot_idl_text)
pivot_strict(pivot_idl_codec)

# Extra IDL that exercises what the project IDL does not (every primitive, typedefs,
# multi-dimensional arrays, nested sequences, inheritance, short keys), compiled by
# fastddsgen so the tests compare against Fast CDR's own bytes. Test-only.
set(_codec_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${_codec_gen})
set(_codec_idl ${CMAKE_CURRENT_SOURCE_DIR}/test/codec_test_types.idl)
add_custom_command(
  OUTPUT ${_codec_gen}/codec_test_types.h ${_codec_gen}/codec_test_types.cxx
         ${_codec_gen}/codec_test_typesPubSubTypes.h ${_codec_gen}/codec_test_typesPubSubTypes.cxx
  COMMAND ${FASTDDSGEN} -replace -cs -d ${_codec_gen} ${_codec_idl}
  DEPENDS ${_codec_idl}
  COMMENT "fastddsgen codec_test_types.idl"
  VERBATIM)
add_library(pivot_idl_codec_test_types STATIC
  ${_codec_gen}/codec_test_types.cxx ${_codec_gen}/codec_test_typesPubSubTypes.cxx)
target_include_directories(pivot_idl_codec_test_types PUBLIC ${_codec_gen})
target_link_libraries(pivot_idl_codec_test_types PUBLIC fastcdr fastrtps)
target_compile_definitions(pivot_idl_codec_test_types PUBLIC
  PIVOT_CODEC_TEST_IDL="${_codec_idl}")

pivot_test(idl_codec_parser_test SOURCES test/parser_test.cc
  LIBS pivot_idl_codec LABELS idl_codec TIMEOUT 60)
pivot_test(idl_codec_cdr_test SOURCES test/cdr_test.cc
  LIBS pivot_idl_codec pivot_idl pivot_idl_codec_test_types LABELS idl_codec TIMEOUT 60)
pivot_test(idl_codec_tools_test SOURCES test/tools_test.cc
  LIBS pivot_idl_codec LABELS idl_codec TIMEOUT 60)
target_compile_definitions(idl_codec_tools_test PRIVATE PIVOT_CODEC_TEST_IDL="${_codec_idl}")

add_executable(bench_idl_codec bench/bench_idl_codec.cc)
target_link_libraries(bench_idl_codec PRIVATE pivot_idl_codec pivot_idl benchmark::benchmark)
pivot_strict(bench_idl_codec)
