#!/usr/bin/env python3
"""Independent re-implementation of the LIGGGHTS 3.8 contact algorithm, used to establish (by experiment)
exactly what LIGGGHTS computes. It integrates each case from its setup.json and compares with the LIGGGHTS
trajectory.csv. The options below switch between the candidate conventions; README.md records which ones
reproduce LIGGGHTS to round-off, and by how much the others miss.

Usage: python3 tests/reference/liggghts/check_model.py [case ...] [--frozen-mass real|infinite]
         [--wall-lever r|r-d/2] [--pair-lever r|r-d/2] [--wall-roll-omega scaled|plain]
         [--history-at-setup yes|no] [--roll-history-at-setup yes|no|apply-not-store]
         [--pair-history-on-separation keep-until-rebuild|reset] [--roll-history-on-separation keep|reset]

Written from the equations of docs/theory/contact.md §1-2 and the observed LIGGGHTS behaviour; no LIGGGHTS code.
Pure Python (no numpy) so every operation is an IEEE double in a known order.
"""
import argparse
import csv
import json
import math
import sys
from pathlib import Path

DATA = Path(__file__).resolve().parents[2] / "data" / "liggghts"


def sub(a, b): return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
def add(a, b): return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
def scl(a, s): return [a[0] * s, a[1] * s, a[2] * s]
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
def norm(a): return math.sqrt(dot(a, a))


class Model:
    def __init__(self, setup, opt):
        self.opt = opt
        mats = setup["materials"]
        self.E = {int(k): v["youngs_modulus"] for k, v in mats.items()}
        self.nu = {int(k): v["poisson_ratio"] for k, v in mats.items()}
        pair = setup["pair"]
        self.e, self.mu, self.mur = pair["restitution"], pair["friction"], pair["rolling_friction"]
        self.p = [dict(q) for q in setup["particles"]]
        for q in self.p:
            r = q["radius"]
            q["m"] = 4.0 * math.pi / 3.0 * r * r * r * 2500.0  # density of glass in every case
            q["x"] = list(q["position"]); q["v"] = list(q["velocity"]); q["w"] = list(q["angular_velocity"])
            q["f"] = [0.0] * 3; q["t"] = [0.0] * 3
        self.walls = setup["walls"]
        self.g = setup["gravity"]
        self.dt = setup["dt"]
        self.rolling = setup.get("rolling_model", "epsd2")
        self.hist = {}   # key -> [xi(3), M(3)]
        self.touching = set()
        self.skin = setup["liggghts"]["skin"]
        self.x_build = [list(q["x"]) for q in self.p]
        self.builds = 0

    def coeffs(self, ti, tj):
        Ei, Ej, ni, nj = self.E[ti], self.E[tj], self.nu[ti], self.nu[tj]
        Ystar = 1.0 / ((1.0 - ni * ni) / Ei + (1.0 - nj * nj) / Ej)                       # docs/theory/contact.md §1.2
        Gstar = 1.0 / (2.0 * (2.0 - ni) * (1.0 + ni) / Ei + 2.0 * (2.0 - nj) * (1.0 + nj) / Ej)
        e = self.e[ti - 1][tj - 1]
        beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)                     # docs/theory/contact.md §1.3
        return Ystar, Gstar, beta, self.mu[ti - 1][tj - 1], self.mur[ti - 1][tj - 1]

    def contact(self, key, en, d, deltan, reff, meff, vr, ci, cj, wi, wj, ti, tj, setup, wall, roll_w):
        """Returns (F on i, torque on i, torque on j)."""
        Ystar, Gstar, beta, mu, mur = self.coeffs(ti, tj)
        sq = math.sqrt(reff * deltan)
        Sn = 2.0 * Ystar * sq
        St = 8.0 * Gstar * sq
        kn = 4.0 / 3.0 * Ystar * sq
        kt = St
        gn = -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(Sn * meff)
        gt = -2.0 * math.sqrt(5.0 / 6.0) * beta * math.sqrt(St * meff)
        vn = dot(vr, en)
        vt = sub(vr, scl(en, vn))
        Fn = -gn * vn + kn * deltan                                                         # limitForce off
        wr = add(scl(wi, ci), scl(wj, cj))
        vtr = sub(vt, cross(wr, en))
        h = self.hist.setdefault(key, [[0.0] * 3, [0.0] * 3])
        xi = h[0]
        if not setup or self.opt.history_at_setup == "yes":
            xi = add(xi, scl(vtr, self.dt))
            xi = sub(xi, scl(en, dot(xi, en)))
        shr = norm(xi)
        Ft = scl(xi, -kt)
        Ftf = mu * abs(Fn)
        if kt * shr > Ftf:
            if shr != 0.0:
                Ft = scl(Ft, Ftf / (kt * shr))
                xi = scl(Ft, -1.0 / kt)
            else:
                Ft = [0.0] * 3
        else:
            Ft = sub(Ft, scl(vtr, gt))
        h[0] = xi
        tor = cross(en, Ft)
        Ti = scl(tor, -ci)
        Tj = scl(tor, -cj)
        if self.rolling == "cdt":
            # CDT as LIGGGHTS computes it: elastic normal force only (kn * deltan, no dashpot); direction of
            # the FULL relative spin, normal part of the torque removed afterwards; arm R* (= r_i for a
            # wall; the lever r_i - deltan/2 misses LIGGGHTS by 8e-4 in the first step).
            mag = norm(roll_w)
            if mag > 0.0:
                arm = reff
                M = scl(roll_w, mur * kn * deltan * arm / mag)
                M = sub(M, scl(en, dot(M, en)))
                Ti = sub(Ti, M)
                Tj = add(Tj, M)
            return add(scl(en, Fn), Ft), Ti, Tj
        # EPSD2 rolling: incremental spring k_r = k_t R*^2, capped at mu_r R* |Fn|
        wrt = sub(roll_w, scl(en, dot(roll_w, en)))
        M = h[1]
        if not setup or self.opt.roll_history_at_setup != "no":
            M = add(M, scl(wrt, self.dt * kt * reff * reff))
        else:
            M = list(M)
        mag, mmax = norm(M), abs(Fn) * reff * mur
        if mag > mmax:
            M = scl(M, mmax / mag)
        if not (setup and self.opt.roll_history_at_setup == "apply-not-store"):
            h[1] = M
        Ti = sub(Ti, M)
        Tj = add(Tj, M)
        return add(scl(en, Fn), Ft), Ti, Tj

    def forces(self, setup=False):
        p = self.p
        for q in p:
            q["f"] = scl(self.g, q["m"]); q["t"] = [0.0] * 3
        seen = set()
        for a in range(len(p)):
            for b in range(a + 1, len(p)):
                i, j = p[a], p[b]
                dl = sub(i["x"], j["x"])
                rs = i["radius"] + j["radius"]
                if dot(dl, dl) >= rs * rs:
                    continue
                d = math.sqrt(dot(dl, dl))
                en = scl(dl, 1.0 / d)
                deltan = rs - d
                mi, mj = i["m"], j["m"]
                meff = mi * mj / (mi + mj)
                if self.opt.frozen_mass == "infinite":
                    if i["frozen"]: meff = mj
                    if j["frozen"]: meff = mi
                reff = i["radius"] * j["radius"] / rs
                if self.opt.pair_lever == "r":
                    ci, cj = i["radius"], j["radius"]
                else:
                    ci, cj = i["radius"] - 0.5 * deltan, j["radius"] - 0.5 * deltan
                key = (i["id"], j["id"])
                seen.add(key)
                F, Ti, Tj = self.contact(key, en, d, deltan, reff, meff, sub(i["v"], j["v"]), ci, cj,
                                         i["w"], j["w"], i["type"], j["type"], setup, False,
                                         sub(i["w"], j["w"]))
                i["f"] = add(i["f"], F); j["f"] = sub(j["f"], F)
                i["t"] = add(i["t"], Ti); j["t"] = add(j["t"], Tj)
            for k, w in enumerate(self.walls):
                i = p[a]
                dist = dot(sub(i["x"], w["point"]), w["normal"])
                en = list(w["normal"]) if dist >= 0 else scl(w["normal"], -1.0)
                dist = abs(dist)
                deltan = i["radius"] - dist
                if deltan < 0:
                    continue
                key = (i["id"], -1 - k)
                seen.add(key)
                ci = i["radius"] if self.opt.wall_lever == "r" else i["radius"] - 0.5 * deltan
                roll_w = i["w"]
                if self.opt.wall_roll_omega == "scaled":
                    roll_w = scl(i["w"], ci / dist)
                F, Ti, _ = self.contact(key, en, dist, deltan, i["radius"], i["m"], i["v"], ci, 0.0,
                                        i["w"], [0.0] * 3, i["type"], w["type"], setup, True, roll_w)
                i["f"] = add(i["f"], F)
                i["t"] = add(i["t"], Ti)
        for key in list(self.hist):
            if key not in seen:
                if key[1] < 0 or self.opt.pair_history_on_separation == "reset":
                    del self.hist[key]          # wall history is always cleared when the contact opens
                elif self.opt.roll_history_on_separation == "reset":
                    self.hist[key][1] = [0.0] * 3
        self.touching = seen

    def neighbour_check(self):
        """LIGGGHTS rebuilds its lists when a particle moved more than skin/2 since the last build; pair
        histories of pairs not touching at the previous force evaluation are dropped then."""
        trig = 0.25 * self.skin * self.skin
        if any(dot(sub(q["x"], x0), sub(q["x"], x0)) > trig for q, x0 in zip(self.p, self.x_build)):
            self.builds += 1
            self.x_build = [list(q["x"]) for q in self.p]
            for key in list(self.hist):
                if key not in self.touching:
                    del self.hist[key]

    def step(self):
        dtf = 0.5 * self.dt
        for q in self.p:
            if q["frozen"]:
                continue
            q["v"] = add(q["v"], scl(q["f"], dtf / q["m"]))
            q["x"] = add(q["x"], scl(q["v"], self.dt))
            q["w"] = add(q["w"], scl(q["t"], dtf / (0.4 * q["radius"] ** 2 * q["m"])))
        self.neighbour_check()
        self.forces()
        for q in self.p:
            if q["frozen"]:
                continue
            q["v"] = add(q["v"], scl(q["f"], dtf / q["m"]))
            q["w"] = add(q["w"], scl(q["t"], dtf / (0.4 * q["radius"] ** 2 * q["m"])))


def compare(case, opt):
    setup = json.loads((DATA / case / "setup.json").read_text())
    ref = {}
    with open(DATA / case / "trajectory.csv") as f:
        for row in csv.DictReader(f):
            ref[(int(row["step"]), int(row["id"]))] = row
    m = Model(setup, opt)
    m.forces(setup=True)
    groups = {"x": ("x", "y", "z"), "v": ("vx", "vy", "vz"), "w": ("wx", "wy", "wz")}
    # scale of each quantity: its largest magnitude over the reference run (errors relative to it)
    scale = {g: max(max(abs(float(r[c])) for c in cs) for r in ref.values()) for g, cs in groups.items()}
    worst = {g: 0.0 for g in groups}
    for s in range(1, setup["steps"] + 1):
        m.step()
        if s % setup["output_every"]:
            continue
        for q in m.p:
            r = ref[(s, q["id"])]
            for g, cs in groups.items():
                err = max(abs(q[g][k] - float(r[c])) for k, c in enumerate(cs)) / scale[g]
                worst[g] = max(worst[g], err)
    return worst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cases", nargs="*")
    ap.add_argument("--frozen-mass", default="real", choices=["real", "infinite"])
    ap.add_argument("--wall-lever", default="r-d/2", choices=["r", "r-d/2"])
    ap.add_argument("--pair-lever", default="r-d/2", choices=["r", "r-d/2"])
    ap.add_argument("--wall-roll-omega", default="scaled", choices=["scaled", "plain"])
    ap.add_argument("--history-at-setup", default="no", choices=["yes", "no"])
    ap.add_argument("--roll-history-at-setup", default="apply-not-store",
                    choices=["yes", "no", "apply-not-store"])
    ap.add_argument("--pair-history-on-separation", default="keep-until-rebuild",
                    choices=["keep-until-rebuild", "reset"])
    ap.add_argument("--roll-history-on-separation", default="keep", choices=["keep", "reset"])
    opt = ap.parse_args()
    cases = opt.cases or ["sphere_sphere", "sphere_wall", "frozen", "cluster", "cluster_cdt"]
    for c in cases:
        w = compare(c, opt)
        print(f"{c:14s} max relative deviation from LIGGGHTS: x {w['x']:.2e}  v {w['v']:.2e}  w {w['w']:.2e}")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
