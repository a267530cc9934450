#!/usr/bin/env bash
# Fetches ARiADNE's DungeonMaps into maps/dungeon/ (test/, and train/ with --train) and checks
# the test set against maps/dungeon/test.sha1. See maps/dungeon/README.md for source and licence.
#   scripts/fetch-dungeon-maps.sh [--train] [--from DIR]
#     --from DIR   copy from a local DungeonMaps folder (holding test/ and train/) instead of
#                  downloading ARiADNE's archive from GitHub
set -euo pipefail
cd "$(dirname "$0")/.."
commit=8d726ad05e6b0c38672f1679baf7fa2b083a0eb0
url="https://codeload.github.com/marmotlab/ARiADNE/tar.gz/$commit"
dest=maps/dungeon
train=0
from=
while [ $# -gt 0 ]; do
  case $1 in
    --train) train=1 ;;
    --from) [ $# -ge 2 ] || { echo "fetch-dungeon-maps: --from needs a folder" >&2; exit 2; }; from=$2; shift ;;
    -h|--help) sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fetch-dungeon-maps: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ -z "$from" ]; then
  echo "downloading $url" >&2
  curl -fsSL --retry 3 "$url" -o "$work/ariadne.tar.gz" ||
    { echo "fetch-dungeon-maps: download failed (no network? use --from DIR)" >&2; exit 1; }
  tar -xzf "$work/ariadne.tar.gz" -C "$work" --wildcards "*/DungeonMaps/*"
  from=$(find "$work" -maxdepth 2 -type d -name DungeonMaps | head -n 1)
  [ -n "$from" ] || { echo "fetch-dungeon-maps: the archive has no DungeonMaps/ folder" >&2; exit 1; }
fi
[ -d "$from/test" ] || { echo "fetch-dungeon-maps: $from has no test/ folder" >&2; exit 1; }

# Check the test set in the staging copy first, so a bad source leaves maps/dungeon untouched.
mkdir -p "$work/stage/test"
while read -r sha name; do
  [ -f "$from/test/$name" ] || { echo "fetch-dungeon-maps: $from/test/$name is missing" >&2; exit 1; }
  got=$(git hash-object "$from/test/$name")
  [ "$got" = "$sha" ] || { echo "fetch-dungeon-maps: $from/test/$name differs from ARiADNE's (blob $got, expected $sha)" >&2; exit 1; }
  cp "$from/test/$name" "$work/stage/test/"
done < "$dest/test.sha1"
rm -rf "$dest/test" && mv "$work/stage/test" "$dest/test"
echo "$dest/test: $(ls "$dest/test" | wc -l) maps, checked against $dest/test.sha1" >&2
if [ "$train" = 1 ]; then
  [ -d "$from/train" ] || { echo "fetch-dungeon-maps: $from has no train/ folder" >&2; exit 1; }
  rm -rf "$dest/train" && mkdir -p "$dest/train" && cp "$from"/train/*.png "$dest/train/"
  echo "$dest/train: $(ls "$dest/train" | wc -l) maps" >&2
fi
