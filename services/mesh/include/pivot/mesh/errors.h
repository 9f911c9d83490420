#pragma once
#include <stdexcept>
#include <string>

namespace pivot::mesh {

/// Thrown for configuration errors (bad flag, bad profile, bad spec) and DDS entity failures.
/// The message always names what was wrong and, for files, the file and line.
class MeshError : public std::runtime_error {
 public:
  explicit MeshError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace pivot::mesh
