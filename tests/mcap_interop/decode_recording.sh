#!/usr/bin/env bash
# decode_recording.sh FILE.mcap: decode a `pivot record` file with readers this project did not
# write (see decode_recording.mjs). Installs the npm packages from package-lock.json if needed.
set -euo pipefail
src="$(cd "$(dirname "$0")" && pwd)"
(
  flock 9
  if [ ! -d "$src/node_modules/@mcap/core" ] || [ ! -d "$src/node_modules/@foxglove/omgidl-serialization" ]; then
    (cd "$src" && npm ci --no-audit --no-fund --loglevel=error)
  fi
) 9>"$src/.npm-install.lock"
exec node "$src/decode_recording.mjs" "$1"
