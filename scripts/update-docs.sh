#!/usr/bin/env bash
# Regenerate the generated part of docs/case-reference.md from the schema (`riverblock schema`).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rb="${RB_BUILD_DIR:-$here/build}/src/app/riverblock"
doc="$here/docs/case-reference.md"
begin='<!-- BEGIN GENERATED: riverblock schema -->'
end='<!-- END GENERATED -->'
{
  sed "/^$begin\$/q" "$doc"
  "$rb" schema
  sed -n "/^$end\$/,\$p" "$doc"
} > "$doc.new"
mv "$doc.new" "$doc"
