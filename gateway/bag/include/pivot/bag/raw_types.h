#pragma once
// Raw DDS type descriptions for project types, from the IDL codec: the bridge between
// pivot_idl_codec (no DDS) and pivot_mesh raw endpoints (no IDL knowledge).
#include "pivot/idl_codec/idl_codec.h"
#include "pivot/mesh/node.h"

#include <string>
#include <vector>

namespace pivot::bag {

using pivot::idl_codec::ProjectTypes;

/// True if `topic` matches any of the glob patterns (fnmatch); `empty_matches` is the answer
/// for an empty pattern list ("no filter" means everything for --topics, nothing for --exclude).
bool MatchesAny(const std::vector<std::string>& patterns, const std::string& topic, bool empty_matches);

/// Raw type info for a project struct: DDS name, keyed flag, maximum size and key hash.
pivot::mesh::RawTypeInfo RawTypeFor(const pivot::idl_codec::Type& type);

}  // namespace pivot::bag
