#!/usr/bin/env python3
"""Write the throughput benchmark's initial state as a LIGGGHTS read_data file (atom_style granular).

Simple-cubic lattice of NX × NY × NZ spheres, radius 1 mm (diameter 2 mm), density 2500 kg/m³,
spacing a = 2.1 mm, centres at ((i + ½) a, (j + ½) a, (k + ½) a); box 0..NX·a × 0..NY·a × 0..NZ·a + 2 mm.
Each velocity component is U(−0.1, 0.1) m/s drawn from Python's random.Random(seed), particle by
particle in lattice order (x fastest), vx then vy then vz; angular velocities are zero.
Atoms lines: `id type diameter density x y z`; Velocities lines: `id vx vy vz wx wy wz`.

Usage: python3 gen_bench_data.py NX NY NZ OUT.data [seed]   (seed default 12345)
  examples/bench.data: python3 examples/gen_bench_data.py 10 10 10 examples/bench.data
  the LIGGGHTS deck's 10k case: python3 examples/gen_bench_data.py 25 25 16 bench10k.data
"""
import random
import sys


def lattice(nx, ny, nz, seed, a=2.1e-3):
    rng = random.Random(seed)
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                pos = tuple((n + 0.5) * a for n in (i, j, k))
                vel = tuple(rng.uniform(-0.1, 0.1) for _ in range(3))
                yield pos, vel


def main():
    if len(sys.argv) not in (5, 6):
        sys.exit(__doc__)
    nx, ny, nz = (int(s) for s in sys.argv[1:4])
    out = sys.argv[4]
    seed = int(sys.argv[5]) if len(sys.argv) == 6 else 12345
    a, diameter, density = 2.1e-3, 2e-3, 2500.0
    box = (nx * a, ny * a, nz * a + 2e-3)
    atoms = list(lattice(nx, ny, nz, seed, a))
    g = "{:.10g}".format
    lines = [f"LIGGGHTS data file: {len(atoms)} spheres, sc lattice a=2.1mm, seed {seed}", "",
             f"{len(atoms)} atoms", "2 atom types", ""]
    lines += [f"0.0 {g(box[0])} xlo xhi", f"0.0 {g(box[1])} ylo yhi", f"0.0 {g(box[2])} zlo zhi", "", "Atoms", ""]
    lines += [f"{n} 1 {g(diameter)} {g(density)} {' '.join(map(g, p))}" for n, (p, _) in enumerate(atoms, 1)]
    lines += ["", "Velocities", ""]
    lines += [f"{n} {' '.join(map(g, v))} 0 0 0" for n, (_, v) in enumerate(atoms, 1)]
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"{out}: {len(atoms)} spheres, box 0..{box[0]:.6g} × 0..{box[1]:.6g} × 0..{box[2]:.6g} m")


if __name__ == "__main__":
    main()
