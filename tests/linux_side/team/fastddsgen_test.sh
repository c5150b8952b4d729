#!/usr/bin/env bash
# The team IDL through another vendor's IDL compiler (eProsima fastddsgen, Debian package) and
# runtime (libfastrtps-dev): generate, compile with nothing but the installed packages, run
# fastddsgen_check (round trip through Fast DDS's serialisation). Exit 77 (skip) without them.
#   fastddsgen_test.sh IDL CHECK_SOURCE WORK_DIR
set -euo pipefail
idl=$1 check=$2 work=$3
command -v fastddsgen >/dev/null || { echo "SKIP: fastddsgen not installed (Debian package fastddsgen)"; exit 77; }
[[ -f /usr/include/fastrtps/TopicDataType.h ]] || { echo "SKIP: libfastrtps-dev not installed"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
fastddsgen -d "$work" -replace "$idl" >"$work/fastddsgen.log" 2>&1 || { cat "$work/fastddsgen.log"; exit 1; }
g++ -std=c++17 -Wall -I"$work" "$check" "$work"/reflex_team.cxx "$work"/reflex_teamPubSubTypes.cxx -lfastrtps -lfastcdr -o "$work/check"
"$work/check"
