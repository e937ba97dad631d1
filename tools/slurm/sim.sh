#!/usr/bin/env bash
# Table 10 simulated grasp trials sweep on Slurm: tools/slurm/sweep.sh sim [options] -- [probgrasp sim flags] (see sweep.sh).
exec "$(dirname "$0")/sweep.sh" sim "$@"
