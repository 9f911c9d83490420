#pragma once
// Raw DDS type descriptions for project types, from the IDL codec: the bridge between
// pivot_idl_codec (no DDS) and pivot_mesh raw endpoints (no IDL knowledge).
#include "pivot/idl_codec/idl_codec.h"
#include "pivot/mesh/node.h"

namespace pivot::bag {

using pivot::idl_codec::ProjectTypes;

/// Raw type info for a project struct: DDS name, keyed flag, maximum size and key hash.
pivot::mesh::RawTypeInfo RawTypeFor(const pivot::idl_codec::Type& type);

}  // namespace pivot::bag
