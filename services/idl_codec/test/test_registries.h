#pragma once
// The registries the codec tests decode with: the project's IDL and the extra test IDL
// (codec_test_types.idl, path from the PIVOT_CODEC_TEST_IDL compile definition).
#include <fstream>
#include <sstream>

#include "pivot/idl_codec/registry.h"

namespace pivot::idl_codec::test_support {

inline const TypeRegistry& Project() { return ProjectTypes(); }

inline const TypeRegistry& TestTypes() {
  static const TypeRegistry reg = [] {
    std::ifstream in(PIVOT_CODEC_TEST_IDL);
    std::stringstream ss;
    ss << in.rdbuf();
    return TypeRegistry::FromSources({{"codec_test_types.idl", ss.str()}});
  }();
  return reg;
}

}  // namespace pivot::idl_codec::test_support
