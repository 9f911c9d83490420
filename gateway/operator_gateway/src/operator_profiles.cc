// The operator API's Fast DDS profile file (kept apart from idl_adapters.cc so that the libFuzzer
// build of the adapters needs no mesh library).
#include <cstdlib>

#include "pivot/mesh/profiles.h"
#include "pivot/operator_gateway/idl_adapters.h"

namespace pivot::operator_gateway {

std::string OperatorProfilePath() {
  if (const char* env = std::getenv("PIVOT_OPERATOR_PROFILE"); env != nullptr && *env != '\0') return env;
  return PIVOT_OPERATOR_PROFILE_DEFAULT;
}

void LoadOperatorProfiles() { pivot::mesh::LoadProfiles(OperatorProfilePath()); }

}  // namespace pivot::operator_gateway
