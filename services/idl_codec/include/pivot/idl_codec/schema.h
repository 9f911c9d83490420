#pragma once
// omgidl schema text for MCAP channels (schema encoding "omgidl", schema name = the type's
// fully qualified name, e.g. "pivot::robot::RobotState").
#include <string>
#include <vector>

#include "pivot/idl_codec/types.h"

namespace pivot::idl_codec {

/// Every named type (struct, enum, typedef) `type` depends on, dependencies first and `type`
/// itself last; each appears once.
std::vector<const Type*> DependencyOrder(const Type& type);

/// Self-contained IDL declaring `type` and all it depends on, in dependency order, each inside
/// its (re)opened modules; bounds and dimensions are written as numbers (constants are folded),
/// @key is kept, other annotations and comments are not. The text parses back (with this
/// library, fastddsgen, or Foxglove's omgidl parser) to the same wire layout.
std::string OmgIdlSchema(const Type& type);

}  // namespace pivot::idl_codec
