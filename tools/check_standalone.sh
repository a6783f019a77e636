#!/usr/bin/env bash
# The repository stands alone: no tracked file may refer to the folder that sits beside
# the checkout on the developers' machines (dot-dot-slash "shared"), because a user's
# clone has nothing beside it. Run by tools/test.sh before anything is built.
set -euo pipefail
# Usage: tools/check_standalone.sh [DIR]   (DIR defaults to the repository)
cd "${1:-$(dirname "$0")/..}"
# The pattern is assembled so that this file does not match itself.
pattern='\.\./'"shared"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  hits=$(git grep -n -I -e "$pattern" -- . || true)
else
  hits=$(grep -rn -I -e "$pattern" --exclude-dir=build\* --exclude-dir=out . || true)
fi
if [ -n "$hits" ]; then
  echo "check_standalone: these lines refer to files outside the repository, which a fresh clone does not have:" >&2
  echo "$hits" >&2
  exit 1
fi
echo "check_standalone: no tracked file refers to files outside the repository"
