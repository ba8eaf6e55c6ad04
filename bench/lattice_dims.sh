#!/usr/bin/env bash
# Print the lattice NX NY NZ of examples/gen_bench_data.py for N spheres: 10000 is 25 25 16 and
# 100000 is 50 50 40 (the LIGGGHTS deck's cases), 1000000 is 100 100 100; another N must be
# nx·nx·nz, and the nx with nz closest to it is taken.
set -euo pipefail
case "${1:?usage: bench/lattice_dims.sh N}" in
  10000) echo "25 25 16" ;;
  100000) echo "50 50 40" ;;
  1000000) echo "100 100 100" ;;
  *) python3 -c "
import sys
n = int(sys.argv[1])
best = None
for nx in range(1, int(round(n ** 0.5)) + 1):
    if n % (nx * nx) == 0:
        nz = n // (nx * nx)
        if best is None or abs(nx - nz) < abs(best[0] - best[1]):
            best = (nx, nz)
if best is None:
    sys.exit(f'no lattice nx x nx x nz of {n} spheres')
print(best[0], best[0], best[1])
" "$1" ;;
esac
