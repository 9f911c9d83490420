#pragma once
// The text of every idl/*.idl file, embedded at build time. The recorder writes it as the
// omgidl schema of each channel; the echo and bag tools parse it to decode CDR payloads.
#include <string_view>
#include <vector>

namespace pivot::idl {

struct IdlFile {
  std::string_view name;  ///< file name, e.g. "robot.idl"
  std::string_view text;  ///< full file content
};

/// All project IDL files, sorted by name.
const std::vector<IdlFile>& IdlFiles();

}  // namespace pivot::idl
