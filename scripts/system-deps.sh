#!/usr/bin/env bash
# Optional system packages. FFmpeg's shared libraries let torchcodec decode LeRobot videos;
# without them lerobot falls back to PyAV, which works but prints a long warning.
set -u
if ! command -v ffmpeg >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  echo "installing ffmpeg (optional, for torchcodec)"
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq ffmpeg) >/dev/null 2>&1 \
    || echo "ffmpeg could not be installed; lerobot will use PyAV"
fi
exit 0
