#include "pivot/mesh/domain.h"

#include <cstdlib>

#include "pivot/mesh/errors.h"

namespace pivot::mesh {

int ParseDomain(const std::string& text, const std::string& source) {
  std::size_t used = 0;
  long value = -1;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) {
    throw MeshError(source + ": domain id '" + text + "' is not an integer");
  }
  if (value < 0 || value > kMaxDomainId) {
    throw MeshError(source + ": domain id " + text + " is outside 0.." +
                    std::to_string(kMaxDomainId));
  }
  return static_cast<int>(value);
}

int ResolveDomain(std::optional<int> flag) {
  if (flag) {
    return ParseDomain(std::to_string(*flag), "--domain");
  }
  if (const char* env = std::getenv("PIVOT_DOMAIN"); env != nullptr && *env != '\0') {
    return ParseDomain(env, "PIVOT_DOMAIN");
  }
  return 0;
}

void ValidateRobotName(const std::string& name, const std::string& source) {
  if (name.size() > kMaxRobotNameLength) {
    throw MeshError(source + ": robot name '" + name + "' is longer than " +
                    std::to_string(kMaxRobotNameLength) + " characters");
  }
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) {
      throw MeshError(source + ": robot name '" + name +
                      "' may only hold letters, digits, '_' and '-'");
    }
  }
}

std::string ResolveRobot(const std::string& flag) {
  if (!flag.empty()) {
    ValidateRobotName(flag, "--robot");
    return flag;
  }
  if (const char* env = std::getenv("PIVOT_ROBOT"); env != nullptr && *env != '\0') {
    ValidateRobotName(env, "PIVOT_ROBOT");
    return env;
  }
  return "";
}

}  // namespace pivot::mesh
