#pragma once
// pivot_idl_codec: handle any project IDL type at run time without generated code.
// See services/idl_codec/README.md.
#include "pivot/idl_codec/cdr.h"
#include "pivot/idl_codec/csv.h"
#include "pivot/idl_codec/key_hash.h"
#include "pivot/idl_codec/registry.h"
#include "pivot/idl_codec/schema.h"
#include "pivot/idl_codec/types.h"
