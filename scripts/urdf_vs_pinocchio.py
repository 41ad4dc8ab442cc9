#!/usr/bin/env python3
"""Compare `eomgen import` + `eomgen eval` with Pinocchio on every URDF of
example-robot-data (not a test: needs `pip install example-robot-data pin`).

For each URDF that Pinocchio's parser loads, fixed base and free-floating
(`--floating` / JointModelFreeFlyer): M, h, vdot (with the URDF joint damping,
which eomgen imports as dampers) and the kinetic energy at random states must
agree to 1e-9 relative (max |difference| / max |value|).

Coordinates: revolute and prismatic angles are the same; a `continuous` joint
is [cos, sin] in Pinocchio. The free joint's linear velocity is in the world
frame here, in the base frame in Pinocchio: v_ours = S v_pin with S = blockdiag(R, 1),
so M_ours = S M_pin S^T, vdot_ours = S a_pin + [R (w x v_lin); 0], and
h_ours = S h_pin - M_ours [R (w x v_lin); 0].

Usage: scripts/urdf_vs_pinocchio.py [--eomgen PATH] [--states N] [ROBOTS_DIR]
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

import numpy as np
import pinocchio as pin

TOL = 1e-9


def robots_dir():
    import sysconfig

    return os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "share", "example-robot-data", "robots")


def joint_blocks(toml_text):
    """(eomgen name, URDF name, kind) of each [[joints]] entry, in file order."""
    out = []
    for block in toml_text.split("[[joints]]")[1:]:
        name = re.search(r'^name = "([^"]+)"', block, re.M).group(1)
        kind = re.search(r'^kind = "([^"]+)"', block, re.M).group(1)
        urdf = re.search(r"^# URDF joint `([^`]+)`", block, re.M)
        out.append((name, urdf.group(1) if urdf else name, kind))
    return out


def rel(a, b):
    a, b = np.asarray(a, float).ravel(), np.asarray(b, float).ravel()
    if a.size == 0 and b.size == 0:
        return 0.0
    scale = np.max(np.abs(b)) if b.size else 0.0
    if a.shape != b.shape or not np.all(np.isfinite(a)):
        return np.inf
    return float(np.max(np.abs(a - b)) / scale) if scale > 0 else float(np.max(np.abs(a - b)))


def compare(eomgen, urdf, floating, states, rng, work):
    try:
        model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer()) if floating else pin.buildModelFromUrdf(urdf)
    except Exception as e:  # noqa: BLE001 (Pinocchio raises many kinds)
        return "pinocchio refuses", str(e).splitlines()[0][:120]
    data = model.createData()
    out = os.path.join(work, "m.toml")
    cmd = [eomgen, "import", urdf, "-o", out, "--gravity", "0,0,-9.81"] + (["--floating"] if floating else [])
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        lines = run.stderr.splitlines()
        problems = [l for l in lines if "×" in l and "problems" not in l]
        first = (problems or [l for l in lines if l.startswith("error")] or [run.stderr[:200]])[0]
        return "eomgen refuses", first.replace(os.path.dirname(urdf) + "/", "").strip()[:200]
    text = open(out).read()
    joints = [j for j in joint_blocks(text) if j[2] != "fixed"]
    worst = 0.0
    for _ in range(states):
        q_pin = pin.randomConfiguration(model, -np.pi * np.ones(model.nq), np.pi * np.ones(model.nq)) if not floating else None
        if floating:
            lo = np.concatenate([-np.ones(3), -np.ones(4), -np.pi * np.ones(model.nq - 7)])
            q_pin = pin.randomConfiguration(model, lo, -lo)
        q_pin = np.where(np.isfinite(q_pin), q_pin, 0.0)
        v_pin = rng.uniform(-1, 1, model.nv)
        q_ours, v_ours, s_rows = [], [], []
        rot, w_cross_v = np.eye(3), np.zeros(3)
        for name, urdf_name, kind in joints:
            if kind == "free":
                jid = 1
            elif model.existJointName(urdf_name):
                jid = model.getJointId(urdf_name)
            else:
                return "mismatch", f"joint {urdf_name} not in Pinocchio's model"
            jm = model.joints[jid]
            iq, iv = jm.idx_q, jm.idx_v
            if kind == "free":
                quat = q_pin[iq + 3 : iq + 7]
                rot = pin.Quaternion(quat[3], quat[0], quat[1], quat[2]).toRotationMatrix()
                vl, w = v_pin[iv : iv + 3], v_pin[iv + 3 : iv + 6]
                q_ours += list(q_pin[iq : iq + 7])
                v_ours += list(rot @ vl) + list(w)
                w_cross_v = rot @ np.cross(w, vl)
                s_rows += [("free", iv)]
            elif jm.nq == 2:  # continuous: [cos, sin]
                q_ours.append(np.arctan2(q_pin[iq + 1], q_pin[iq]))
                v_ours.append(v_pin[iv])
                s_rows += [("one", iv)]
            else:
                q_ours.append(q_pin[iq])
                v_ours.append(v_pin[iv])
                s_rows += [("one", iv)]
        if len(v_ours) != model.nv:
            return "mismatch", f"nv {len(v_ours)} vs Pinocchio {model.nv}"
        # S (orthogonal) maps Pinocchio velocities to ours.
        S = np.zeros((model.nv, model.nv))
        row = 0
        for what, iv in s_rows:
            if what == "free":
                S[row : row + 3, iv : iv + 3] = rot
                S[row + 3 : row + 6, iv + 3 : iv + 6] = np.eye(3)
                row += 6
            else:
                S[row, iv] = 1.0
                row += 1
        sdot_v = np.zeros(model.nv)
        if floating:
            sdot_v[:3] = w_cross_v
        tau = -model.damping * v_pin
        m_pin = pin.crba(model, data, q_pin)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        h_pin = pin.rnea(model, data, q_pin, v_pin, np.zeros(model.nv))
        a_pin = pin.aba(model, data, q_pin, v_pin, tau)
        t_pin = pin.computeKineticEnergy(model, data, q_pin, v_pin)
        m_ref = S @ m_pin @ S.T
        ev = subprocess.run(
            [eomgen, "eval", out, "--compact", "--q", ",".join(map(repr, map(float, q_ours))), "--v", ",".join(map(repr, map(float, v_ours)))],
            capture_output=True,
            text=True,
        )
        if ev.returncode != 0:
            return "eomgen eval fails", ev.stderr.strip()[:160]
        got = json.loads(ev.stdout)
        errors = {
            "M": rel(got["mass_matrix"], m_ref),
            "h": rel(got["bias"], S @ h_pin - m_ref @ sdot_v),
            "vdot": rel(got["vdot"], S @ a_pin + sdot_v),
            "T": rel([got["kinetic_energy"]], [t_pin]),
        }
        worst = max(worst, max(errors.values()))
        if worst > TOL:
            return "differs", ", ".join(f"{k} {v:.1e}" for k, v in errors.items())
    return "pass", f"max rel {worst:.1e}"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("robots", nargs="?", default=robots_dir())
    p.add_argument("--eomgen", default=os.environ.get("EOMGEN", "eomgen"))
    p.add_argument("--states", type=int, default=3)
    args = p.parse_args()
    rng = np.random.default_rng(7)
    urdfs = sorted(os.path.join(d, f) for d, _, fs in os.walk(args.robots) for f in fs if f.endswith(".urdf"))
    counts = {}
    with tempfile.TemporaryDirectory() as work:
        for urdf in urdfs:
            for floating in (False, True):
                verdict, detail = compare(args.eomgen, urdf, floating, args.states, rng, work)
                counts[verdict] = counts.get(verdict, 0) + 1
                name = os.path.relpath(urdf, args.robots)
                print(f"{verdict:18} {'floating' if floating else 'fixed':8} {name}: {detail}", flush=True)
    print(", ".join(f"{v}: {n}" for v, n in sorted(counts.items())))
    return 0 if counts.get("differs", 0) == 0 and counts.get("mismatch", 0) == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
