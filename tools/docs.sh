#!/usr/bin/env bash
# The documentation site from docs/ (MkDocs, offline): build/site/index.html.
# Strict: a broken link or anchor, or a page missing from the nav, fails it.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
tools/setup.sh >/dev/null
# Not --quiet: it hides the warnings that strict mode counts, and a broken link passes.
exec .venv/bin/mkdocs build --strict "$@"
