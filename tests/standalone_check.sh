#!/usr/bin/env bash
# The repository stands alone: no file in it may refer to the folder "shared" beside it (../ + shared), which a
# user who clones only this repository does not have. Lists the offending files and fails if there are any.
# Usage: tests/standalone_check.sh [SOURCE_DIR [BINARY_DIR]]
# Files checked: with git, every tracked file plus every untracked file that .gitignore does not exclude;
# without git (a source tarball), every file under SOURCE_DIR except .git, build*/, out/ and BINARY_DIR.
set -euo pipefail
root="$(cd "${1:-$(dirname "${BASH_SOURCE[0]}")/..}" && pwd)"
binary="${2:-}"
self="tests/standalone_check.sh"
needle="../""shared"  # split so that this script does not match itself

list_files() {
  if [ -e "$root/.git" ] && command -v git >/dev/null 2>&1 && git -C "$root" rev-parse --git-dir >/dev/null 2>&1; then
    git -C "$root" ls-files -z --cached --others --exclude-standard
  else
    local prune=(-name .git -o -path "$root/build*" -o -path "$root/out")
    if [ -n "$binary" ] && [ -d "$binary" ]; then prune+=(-o -path "$(cd "$binary" && pwd)"); fi
    (cd "$root" && find . \( "${prune[@]}" \) -prune -o -type f -print0 | sed -z 's|^\./||')
  fi
}

offending=()
while IFS= read -r -d '' f; do
  [ "$f" = "$self" ] && continue
  [ -f "$root/$f" ] || continue  # tracked but deleted in the working tree
  if grep -qF -e "$needle" -- "$root/$f"; then offending+=("$f"); fi
done < <(list_files)

if [ "${#offending[@]}" -gt 0 ]; then
  echo "these files refer to $needle/ (outside the repository); use paths inside it (data/maps, docs/...):" >&2
  for f in "${offending[@]}"; do
    echo "  $f" >&2
    grep -nF -e "$needle" -- "$root/$f" | head -n 3 | cut -c1-200 | sed 's/^/      /' >&2
  done
  exit 1
fi
echo "no file refers to $needle/"
