#!/usr/bin/env bash
# Prints the path of a Python 3 that can import matplotlib and numpy (Debian's
# /usr/bin/python3 first: the python3 first on PATH may be another one).
# SALSA_PYTHON overrides the search. Exits 1 with a message when none works.
for candidate in "${SALSA_PYTHON:-}" /usr/bin/python3 "$(command -v python3 2>/dev/null)"; do
  [ -n "$candidate" ] && [ -x "$candidate" ] || continue
  if "$candidate" -c "import matplotlib, numpy" >/dev/null 2>&1; then
    echo "$candidate"
    exit 0
  fi
done
echo "find_python: no Python 3 with matplotlib and numpy found; run 'apt-get install python3-matplotlib python3-numpy' (Debian's /usr/bin/python3) or set SALSA_PYTHON" >&2
exit 1
