#!/usr/bin/env bash
# CTest mcap_interop_node: write a small MCAP with the C++ writer, then open and decode it with
# the npm packages @mcap/core and @foxglove/omgidl-serialization (decode.mjs).
# Then the other direction: encode.mjs writes a file with @mcap/core's writer and
# mcap_interop_read reads it with pivot::mcap::Reader.
# Usage: run_interop.sh WRITER_EXE READER_EXE ROBOT_IDL SOURCE_DIR WORK_DIR
# Exit 77 (CTest skip) when node or npm is not installed.
set -euo pipefail
writer=$1 reader=$2 idl=$3 src=$4 work=$5
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "SKIP: node/npm not installed (Debian: apt-get install nodejs npm)"
  exit 77
fi
mkdir -p "$work"
"$writer" "$work/interop.mcap" "$work/expected.json"
# node_modules lives next to package.json (git-ignored). Several build trees may run this test
# at once, so the install is serialized with a lock.
(
  flock 9
  if [ ! -d "$src/node_modules/@mcap/core" ] || [ ! -d "$src/node_modules/@foxglove/omgidl-serialization" ]; then
    echo "installing npm packages (npm ci) in $src"
    (cd "$src" && npm ci --no-audit --no-fund --loglevel=error)
  fi
) 9>"$src/.npm-install.lock"
node "$src/decode.mjs" "$work/interop.mcap" "$work/expected.json"
# The file Recover() rebuilt from a cut copy opens and decodes too.
node "$src/decode.mjs" "$work/interop.mcap.recovered.mcap" "$work/expected.json" prefix
# Files written by @mcap/core read with pivot::mcap::Reader.
node "$src/encode.mjs" "$idl" "$work/from_node.mcap"
"$reader" "$work/from_node.mcap"
