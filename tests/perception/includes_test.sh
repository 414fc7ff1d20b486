#!/bin/sh
# Perception takes observations, not the world: no header of the simulator (lib/sim) or of the
# glue that renders it (lib/viz) in lib/perception. $1: the source directory.
if grep -rn '#include "sim/\|#include "viz/' "$1/lib/perception"; then
  echo "lib/perception includes sim/ or viz/ (above): hand it DepthViews instead" >&2
  exit 1
fi
