"""Prints the Markdown table of benches/pinocchio/run.sh from bench's JSON lines
(time mode) or callgrind's dumps (--callgrind mode)."""

import argparse
import json
import pathlib
import platform
import re
import sys

FUNCTIONS = [
    ("fd", "FD: eomgen `forward_dynamics` / Pinocchio `aba`"),
    ("mass", "M: eomgen `mass_matrix` / Pinocchio `crba`"),
    ("id", "ID: eomgen `inverse_dynamics` / Pinocchio `rnea`"),
    ("aba_derivatives", "dFD: eomgen `forward_dynamics_derivatives` / Pinocchio `computeABADerivatives`"),
]


def cpu_model():
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown CPU"


def callgrind_counts(directory):
    """{(model, function, side): instructions} from the dumps' descriptions."""
    counts = {}
    for dump in sorted(pathlib.Path(directory).glob("out.*")):
        text = dump.read_text(errors="replace")
        desc = re.search(r"^desc: Trigger: Client Request: (\S+)/(\S+)/(\S+)$", text, re.M)
        total = re.search(r"^(?:summary|totals): (\d+)", text, re.M)
        if desc and total:
            counts[desc.groups()] = int(total.group(1))
    return counts


def ratio(pinocchio, eomgen):
    if not (pinocchio and eomgen) or pinocchio != pinocchio or eomgen != eomgen:
        return "—"
    return f"{pinocchio / eomgen:.1f}x"


def number(x):
    if x is None or x != x:
        return "—"
    return f"{x:.0f}"


def rows(results, values, robots):
    """Bundled models first (by name), then the robots in robots.txt order."""
    order = {name: i for i, name in enumerate(robots)}
    out = []
    for r in sorted(results, key=lambda r: (r["model"] in order, order.get(r["model"], 0), r["model"])):
        label = r["model"]
        if r["model"] in robots:
            label += f" (URDF, {robots[r['model']]} base)"
        cells = [label, str(r["nq"]), str(r["nv"])]
        if r["agree"]:
            for key, _ in FUNCTIONS:
                e, p = values(r, key, "eomgen"), values(r, key, "pinocchio")
                cells += [number(e), number(p), ratio(p, e)]
        else:
            cells += ["**disagrees with Pinocchio: not measured**"] + [""] * 11
        for errs in ([r["err_fd"], r["err_mass"], r["err_id"]], [r["err_dq"], r["err_dv"], r["err_du"]]):
            cells.append("NaN" if any(x != x for x in errs) else f"{max(errs):.0e}")
        out.append("| " + " | ".join(cells) + " |")
    return out


def main():
    ap = argparse.ArgumentParser()
    for name in ["mode", "results", "robots", "generation-failures", "left-out", "callgrind-dir", "pinocchio", "clock", "load", "cpu", "command", "states"]:
        ap.add_argument("--" + name, required=True)
    a = ap.parse_args()
    results = [json.loads(line) for line in pathlib.Path(a.results).read_text().splitlines() if line.strip()]
    if a.mode == "time":
        clock = "thread CPU time" if a.clock == "thread" else "wall clock"
        unit = f"ns per call, {clock}, best of the repetitions"
        values = lambda r, f, side: r.get(f"{side}_{f}")
    else:
        unit = f"instructions per call, callgrind, one pass over {a.states} states"
        counts = callgrind_counts(a.callgrind_dir)
        states = int(a.states)
        def values(r, f, side):
            total = counts.get((r["model"], f, side))
            if total is None:
                return None
            # The eomgen side's copy of the states into arrays, measured alone.
            return (total - counts.get((r["model"], f, side + "-setup"), 0)) / states

    where = f"core {a.cpu} of {cpu_model()}" if a.mode == "time" else cpu_model()
    print(f"`{a.command.strip()}` ({unit}; Pinocchio {a.pinocchio}, g++ -O3; {where};")
    print(f"load average at start {a.load})")
    print()
    head = ["model", "nq", "nv"]
    for key, _ in FUNCTIONS:
        label = {"fd": ("FD eomgen", "ABA Pinocchio"), "mass": ("M eomgen", "CRBA Pinocchio"), "id": ("ID eomgen", "RNEA Pinocchio"),
                 "aba_derivatives": ("dFD eomgen", "ABA derivatives Pinocchio")}[key]
        head += [label[0], label[1], "ratio"]
    head += ["max rel. diff", "max rel. diff dFD"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    robots = [line.split("\t") for line in pathlib.Path(a.robots).read_text().splitlines()]
    robots = [r for r in robots if len(r) == 4]
    print("\n".join(rows(results, values, {r[0]: r[1] for r in robots if r[3] == "imported"})))
    print()
    print("Ratio = Pinocchio / eomgen (above 1: the generated code is faster). M: eomgen's `mass_matrix`")
    print("returns the full symmetric matrix, Pinocchio's `crba` fills the upper triangle. dFD: eomgen's")
    print("`forward_dynamics_derivatives` (d vdot / d q~, d vdot / d v, d vdot / d u) against Pinocchio's")
    print("`computeABADerivatives` (ddq_dq, ddq_dv, Minv; it also computes ddq). Max rel. diff: largest of")
    print("the FD, M and ID differences between the two sides over 8 states, each relative to the largest")
    print("entry (the run stops timing a model above 1e-9); dFD: the same for the three derivative matrices,")
    print("each relative to the largest entry of the three, Pinocchio's converted to eomgen's tangent chart")
    print("(bench.cpp, `pinocchio_derivatives`; limit 1e-8).")
    refused = [r for r in robots if r[3].startswith("refused")]
    failed = [line.split("\t", 1) for line in pathlib.Path(a.generation_failures).read_text().splitlines() if line]
    if failed:
        print("**Generation failed** (not measured): " + "; ".join(f"{f[0]}: {f[-1]}" for f in failed))
    left_out = [line.split("\t", 1) for line in pathlib.Path(a.left_out).read_text().splitlines() if line]
    if left_out:
        print("Left out (no Pinocchio counterpart): " + "; ".join(f"{f[0]}: {f[-1]}" for f in left_out))
    if refused:
        print("Not imported by `eomgen import` today: " + "; ".join(f"{r[0]} ({r[2]}): {r[3][len('refused: '):]}" for r in refused))
    return 0


if __name__ == "__main__":
    sys.exit(main())
