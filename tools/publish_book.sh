#!/usr/bin/env bash
# Publish the book: build the HTML from scratch (executing every notebook),
# then commit it to the gh-pages branch with ghp-import.
#
#   tools/publish_book.sh --push              # build, commit to gh-pages, push to origin (GitHub Pages)
#   tools/publish_book.sh                     # build and commit to the local gh-pages branch only
#   tools/publish_book.sh --no-build --html DIR --repo REPO
#                                             # commit an already built DIR into the git repository REPO
#
# Options: --no-build (use the HTML already in --html), --html DIR (default
# _build/html), --repo DIR (the git repository that receives gh-pages; default
# this repository), --push (push gh-pages to --remote, default origin, with
# --force: gh-pages holds only built output), --remote NAME.
# The tools come from $RLV_IGC_BIN, else .venv/bin of this repository, else PATH.
# ghp-import -n adds .nojekyll, so GitHub Pages serves the _static/ folders.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
html="$root/_build/html"
repo="$root"
build=1
push=()
remote=origin
while [[ $# -gt 0 ]]; do
  case "$1" in
    --no-build) build=0; shift ;;
    --html) html="$(cd "$2" && pwd)"; shift 2 ;;
    --repo) repo="$(cd "$2" && pwd)"; shift 2 ;;
    --push) push=(-p -f); shift ;;
    --remote) remote="$2"; shift 2 ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) echo "publish_book.sh: unknown argument $1 (try --help)" >&2; exit 2 ;;
  esac
done
bin="${RLV_IGC_BIN:-}"
if [[ -z "$bin" && -x "$root/.venv/bin/jupyter-book" ]]; then bin="$root/.venv/bin"; fi
tool() { if [[ -n "$bin" ]]; then echo "$bin/$1"; else command -v "$1"; fi; }

if [[ $build == 1 ]]; then
  # From scratch: no execution cache, warnings are errors (tools/build_book.py: the
  # notebooks two at a time, then jupyter-book). Without MPLBACKEND the kernels use
  # the inline backend (with MPLBACKEND=Agg they keep no figures).
  unset MPLBACKEND
  rm -rf "$root/_build"
  (cd "$root" && "$(tool python)" tools/build_book.py -W -n --keep-going)
  html="$root/_build/html"
fi
for f in index.html notebooks/results.html; do
  [[ -f "$html/$f" ]] || { echo "publish_book.sh: $html/$f is missing: is $html a built book?" >&2; exit 1; }
done
rev="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
(cd "$repo" && "$(tool ghp-import)" -n "${push[@]}" -r "$remote" -b gh-pages \
    -m "book built from rlv-igc $rev" "$html")
echo "publish_book.sh: $html -> gh-pages of $repo${push:+ (pushed to $remote)}"
