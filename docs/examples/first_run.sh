# Getting started from the command line: run, inspect, resume.
set -euo pipefail
pysed run --preset paper-water --shields 0.4 --size small --until 4 -o first-run.h5 --bed.thickness 4
pysed info first-run.h5
pysed resume first-run.h5 --until 8      # continues bit-identically from the checkpoint
pysed plot first-run.h5 -o first-run-plots
