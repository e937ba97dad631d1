#!/usr/bin/env bash
# Table 6 Monte Carlo sweep on Slurm: tools/slurm/sweep.sh montecarlo [options] -- [probgrasp montecarlo flags] (see sweep.sh).
exec "$(dirname "$0")/sweep.sh" montecarlo "$@"
