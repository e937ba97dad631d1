#!/usr/bin/env bash
# Table 4/5 eval sweep on Slurm: tools/slurm/sweep.sh eval [options] -- [probgrasp eval flags] (see sweep.sh).
exec "$(dirname "$0")/sweep.sh" eval "$@"
