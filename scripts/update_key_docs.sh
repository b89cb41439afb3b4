#!/usr/bin/env bash
# Regenerates the key table of docs/scenario-schema.md (between its "keys" markers) from the key tables,
# through `flockbox keys --markdown`. tests/app/test_scenario_keys.cpp fails until this is run after a
# key table changes.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${1:-build/flockbox}"
table="$("$BIN" keys --markdown)"
python3 - "$table" <<'PY'
import sys
path = "docs/scenario-schema.md"
doc = open(path, encoding="utf-8").read()
begin = doc.index("<!-- keys:begin")
first = doc.index("\n", begin) + 1
end = doc.index("<!-- keys:end -->")
new = doc[:first] + sys.argv[1] + "\n" + doc[end:]
tmp = path + ".tmp"
open(tmp, "w", encoding="utf-8").write(new)
import os
os.replace(tmp, path)
PY
echo "docs/scenario-schema.md: key table regenerated"
