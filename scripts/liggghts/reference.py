#!/usr/bin/env python3
"""Independent reference integrator of LIGGGHTS 3.8's contact law, written from the equations
(not from LIGGGHTS code) for the grains comparison cases.

Model (LIGGGHTS 3.8: pair_style gran model hooke/stiffness tangential history rolling_friction cdt
absolute_damping on tangential_damping off; fix wall/gran ... primitive type 1 {x,y,z}plane; fix
nve/sphere).  All vectors 3-D, SI units.  See README.md in this folder for the derivation notes.

  pair i-j (i before j in file order):
    d = x_i - x_j, r = |d|, n = d/r (points from j to i), overlap dn = r_i + r_j - r  (contact if r < r_i + r_j)
  wall with unit normal w through point p (particle side):
    h = (x - p).w, n = w, overlap dn = r_i - h, r = h                               (contact if h - r_i <= 0)
  lever arms  c_i = r_i - dn/2, c_j = r_j - dn/2 (wall: c_i = r_i - dn/2)
  v_rel = v_i - v_j (wall: v_j = 0),  vn = v_rel.n,  vt = v_rel - vn n
  contact-point slip velocity  u = vt - (c_i w_i + c_j w_j) x n   (wall: - c_i w_i x n)
  normal force   Fn = k_n dn - g_n vn     (signed scalar, NOT clamped: tension allowed)
                 g_n = 2 beta sqrt(m_eff k_n), beta = -ln e / sqrt(pi^2 + ln^2 e), m_eff = m_i m_j/(m_i+m_j) (wall: m_i)
  tangential spring s (history, zero at contact start):
                 s <- s + u dt ;  s <- s - (s.n) n   (projected, not rescaled)
                 Ft = -k_t s ; if k_t|s| > mu |Fn| : Ft <- Ft mu|Fn|/(k_t|s|), s <- -Ft/k_t
                 (no tangential damping)
  force on i  F = Fn n + Ft, on j: -F
  torque from Ft: T_i = -c_i n x Ft, T_j = -c_j n x Ft
  rolling (CDT): pair: wr = w_i - w_j ; wall: wr = w_i ;   if |wr| > 0:
                 Tr = mu_r (k_n dn) r_eff wr/|wr| ; Tr <- Tr - (Tr.n) n ;  T_i -= Tr, T_j += Tr
                 r_eff = r_i r_j/(r_i + r_j) (wall: r_i)
  history reset when the contact opens.
  integrator (velocity Verlet, fix nve/sphere): v += dt/2 F/m ; x += dt v ; w += dt/2 T/I ;
                 forces(x, v, w) ; v += dt/2 F/m ; w += dt/2 T/I ;  I = 2/5 m r^2
  forces at step 0 are computed before the first step (no history update at setup).

Usage: reference.py SCENE.toml --out DIR   (writes DIR/motion_data.txt in grains' format)
       [--every N] (default: [output] motion_every, else 1)
       [--trace] prints per-contact stick/slip statistics to stderr.
       [--variant NAME] deliberately deviates from LIGGGHTS (sensitivity study; see --help).
"""
import argparse
import math
import os
import sys
import tomllib


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def scale(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def beta_of(e):
    le = math.log(e)
    return -le / math.sqrt(math.pi ** 2 + le * le)


class Particle:
    def __init__(self, p, mat):
        self.r = float(p["radius"])
        self.x = [float(c) for c in p["position"]]
        self.v = [float(c) for c in p.get("velocity", [0.0, 0.0, 0.0])]
        self.w = [float(c) for c in p.get("angular_velocity", [0.0, 0.0, 0.0])]
        self.mat = mat
        self.m = 4.0 * math.pi / 3.0 * self.r * self.r * self.r * mat["density"]
        self.inertia = 0.4 * self.m * self.r * self.r
        self.f = [0.0, 0.0, 0.0]
        self.t = [0.0, 0.0, 0.0]


def mixed(a, b, key, default=0.0):
    return 0.5 * (float(a.get(key, default)) + float(b.get(key, default)))


class Stats:
    def __init__(self):
        self.steps = 0
        self.slip = 0
        self.tension = 0
        self.transitions = []  # (step, "stick"/"slip")
        self.state = None
        self.first = None
        self.last = None

    def record(self, step, slipping, fn):
        if self.first is None:
            self.first = step
        self.last = step
        self.steps += 1
        if slipping:
            self.slip += 1
        if fn < 0.0:
            self.tension += 1
        st = "slip" if slipping else "stick"
        if st != self.state:
            self.transitions.append((step, st))
            self.state = st


VARIANT = set()  # deliberate deviations from LIGGGHTS, for --variant (sensitivity study only)


def contact(pi, pj, n, dn, r, vj, history, dt, update, mat_i, mat_j, stats, step):
    """Force/torque for one contact. pj None = wall. Returns nothing, accumulates into particles."""
    kn = mixed(mat_i, mat_j, "normal_stiffness")
    kt = 0.5 * (float(mat_i.get("tangential_stiffness", mat_i["normal_stiffness"]))
                + float(mat_j.get("tangential_stiffness", mat_j["normal_stiffness"])))
    e = mixed(mat_i, mat_j, "restitution")
    mu = mixed(mat_i, mat_j, "sliding_friction")
    mur = mixed(mat_i, mat_j, "rolling_friction")
    if pj is None:
        meff = pi.m
        reff = pi.r
    else:
        meff = pi.m * pj.m / (pi.m + pj.m)
        reff = pi.r * pj.r / (pi.r + pj.r)
    gn = 2.0 * beta_of(e) * math.sqrt(meff * kn)

    vr = sub(pi.v, vj)
    vn = dot(vr, n)
    vt = sub(vr, scale(n, vn))
    ci = pi.r - 0.5 * dn
    if pj is not None:
        cj = pj.r - 0.5 * dn
    if "bare_arm" in VARIANT:
        ci = pi.r
        cj = pj.r if pj is not None else None
    if "distance_arm" in VARIANT:
        ci = pi.r * r / (pi.r + pj.r) if pj is not None else r
        cj = pj.r * r / (pi.r + pj.r) if pj is not None else None
    spin = scale(pi.w, ci)
    if pj is not None:
        spin = add(spin, scale(pj.w, cj))
    u = sub(vt, cross(spin, n))

    fn = kn * dn - gn * vn
    if "no_tension" in VARIANT:
        fn = max(fn, 0.0)
    s = history
    if update:
        if "rescale" in VARIANT:
            old = norm(s)
            s[:] = sub(s, scale(n, dot(s, n)))
            new = norm(s)
            if new > 0.0:
                s[:] = scale(s, old / new)
            s[:] = add(s, scale(u, dt))
        else:
            s[:] = add(s, scale(u, dt))
            sn = dot(s, n)
            s[:] = sub(s, scale(n, sn))
    smag = norm(s)
    ft = scale(s, -kt)
    slipping = False
    cap = mu * abs(fn)
    if "cap_clamped" in VARIANT:
        cap = mu * max(fn, 0.0)
    if "cap_elastic" in VARIANT:
        cap = mu * kn * dn
    if kt * smag > cap:
        slipping = True
        if smag != 0.0:
            ratio = cap / (kt * smag)
            ft = scale(ft, ratio)
            if update:
                s[:] = scale(ft, -1.0 / kt)
        else:
            ft = [0.0, 0.0, 0.0]
    if stats is not None and update:
        stats.record(step, slipping, fn)

    force = add(scale(n, fn), ft)
    nxft = cross(n, ft)
    pi.f = add(pi.f, force)
    pi.t = add(pi.t, scale(nxft, -ci))
    if pj is not None:
        pj.f = sub(pj.f, force)
        pj.t = add(pj.t, scale(nxft, -cj))

    # rolling friction, constant directional torque
    wr = pi.w if pj is None else sub(pi.w, pj.w)
    wrmag = norm(wr)
    if wrmag > 0.0 and mur > 0.0:
        fr = abs(fn) if "rolling_total" in VARIANT else kn * dn
        tr = scale(wr, mur * fr * reff / wrmag)
        if "rolling_project_first" in VARIANT:
            wt = sub(wr, scale(n, dot(wr, n)))
            tr = scale(wt, mur * fr * reff / norm(wt))
        else:
            tr = sub(tr, scale(n, dot(tr, n)))
        pi.t = sub(pi.t, tr)
        if pj is not None:
            pj.t = add(pj.t, tr)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--out", required=True)
    ap.add_argument("--every", type=int, default=None)
    ap.add_argument("--trace", action="store_true")
    ap.add_argument("--variant", action="append", default=[],
                    choices=["bare_arm", "distance_arm", "no_tension", "cap_clamped", "cap_elastic", "rescale",
                             "rolling_total", "rolling_project_first", "symplectic_euler"],
                    help="deliberately deviate from LIGGGHTS (to measure how much each convention matters)")
    a = ap.parse_args()
    VARIANT.update(a.variant)

    with open(a.scene, "rb") as fh:
        sc = tomllib.load(fh)
    sim = sc["simulation"]
    dt = float(sim["time_step"])
    nsteps = int(sim["steps"])
    g = [float(c) for c in sim.get("gravity", [0.0, 0.0, 0.0])]
    for key, want in (("integrator", "velocity_verlet"), ("normal_damping", "formula"),
                      ("normal_tension", True), ("tangential_damping", False),
                      ("rolling_normal_force", "elastic")):
        if sim.get(key) != want:
            sys.exit(f"reference.py: [simulation] {key} must be {want!r} (the LIGGGHTS law), got {sim.get(key)!r}")
    mats = {m["name"]: m for m in sc["material"]}
    first_mat = sc["material"][0]
    parts = [Particle(p, mats[p["material"]] if "material" in p else first_mat) for p in sc.get("particle", [])]
    walls = []
    for w in sc.get("wall", []):
        nrm = [float(c) for c in w["normal"]]
        l = norm(nrm)
        walls.append(([float(c) for c in w["point"]], scale(nrm, 1.0 / l),
                      mats[w["material"]] if "material" in w else first_mat, w.get("name", "wall")))
    every = a.every or int(sc.get("output", {}).get("motion_every", 1))

    pair_hist = {}
    wall_hist = {}
    stats = {}

    def forces(step, update):
        for p in parts:
            p.f = scale(g, p.m)
            p.t = [0.0, 0.0, 0.0]
        for i in range(len(parts)):
            for j in range(i + 1, len(parts)):
                pi, pj = parts[i], parts[j]
                d = sub(pi.x, pj.x)
                rsq = dot(d, d)
                rs = pi.r + pj.r
                if rsq < rs * rs:
                    r = math.sqrt(rsq)
                    n = scale(d, 1.0 / r)
                    h = pair_hist.setdefault((i, j), [0.0, 0.0, 0.0])
                    st = stats.setdefault(("pair", i, j), Stats()) if a.trace else None
                    contact(pi, pj, n, rs - r, r, pj.v, h, dt, update, pi.mat, pj.mat, st, step)
                else:
                    pair_hist.pop((i, j), None)
        for i, p in enumerate(parts):
            for k, (pt, wn, wm, wname) in enumerate(walls):
                hgt = dot(sub(p.x, pt), wn)
                if hgt - p.r <= 0.0:
                    h = wall_hist.setdefault((i, k), [0.0, 0.0, 0.0])
                    st = stats.setdefault(("wall", i, wname), Stats()) if a.trace else None
                    contact(p, None, wn, p.r - hgt, hgt, [0.0, 0.0, 0.0], h, dt, update, p.mat, wm, st, step)
                else:
                    wall_hist.pop((i, k), None)

    os.makedirs(a.out, exist_ok=True)
    out = open(os.path.join(a.out, "motion_data.txt"), "w")
    out.write("step,time,id,radius,x,y,z,rx,ry,rz,vx,vy,vz,wx,wy,wz\n")

    def dump(step):
        for i, p in enumerate(parts):
            vals = [step, repr(step * dt), i, repr(p.r)] + [repr(c) for c in p.x] + ["0", "0", "0"] \
                + [repr(c) for c in p.v] + [repr(c) for c in p.w]
            out.write(",".join(str(v) for v in vals) + "\n")

    forces(0, False)
    dump(0)
    for step in range(1, nsteps + 1):
        if "symplectic_euler" in VARIANT:
            # v += dt F(x)/m, x += dt v (forces from the previous step's state)
            for p in parts:
                p.v = add(p.v, scale(p.f, dt / p.m))
                p.w = add(p.w, scale(p.t, dt / p.inertia))
                p.x = add(p.x, scale(p.v, dt))
            forces(step, True)
            if step % every == 0:
                dump(step)
            continue
        for p in parts:
            dtfm = 0.5 * dt / p.m
            p.v = add(p.v, scale(p.f, dtfm))
            p.x = add(p.x, scale(p.v, dt))
            p.w = add(p.w, scale(p.t, 0.5 * dt / p.inertia))
        forces(step, True)
        for p in parts:
            dtfm = 0.5 * dt / p.m
            p.v = add(p.v, scale(p.f, dtfm))
            p.w = add(p.w, scale(p.t, 0.5 * dt / p.inertia))
        if step % every == 0:
            dump(step)
    out.close()
    if a.trace:
        for key, s in stats.items():
            print(f"{key}: steps in contact {s.steps} (first {s.first}, last {s.last}), slipping {s.slip}, "
                  f"tension {s.tension}, phases {s.transitions}", file=sys.stderr)


if __name__ == "__main__":
    main()
