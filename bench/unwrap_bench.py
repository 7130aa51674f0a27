#!/usr/bin/env python3
"""Texture atlases side by side: `mercator unwrap` (or `mercator atlas` when unwrap is not
there), xatlas (npm xatlas-web, wasm, run by node) and Blender's Smart UV Project (blender -b),
each tool's OBJ measured with the same `mercator metrics` (one definition for all).

Usage: bench/unwrap_bench.py [--bin build/bin/mercator] [--runs 3] [--out bench-out/unwrap]
                             [--meshes fandisk,bunny00,...] [--tools mercator,xatlas,blender]
Needs: node + `npm ci` in bench/xatlas, blender (apt install blender). Prints a markdown table:
time is the tool's own in-process wall time (median of --runs), process wall / CPU (user + system)
the whole process's (medians), peak memory its maximum resident set (largest of the runs)."""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "meshes")
MESHES = {
    "fandisk": ("fandisk.off", 0),
    "bunny00": ("bunny00.off", 0),
    "elephant": ("elephant.off", 0),
    "lion-head loop1": ("lion-head.off", 1),
    "lion-head loop2": ("lion-head.off", 2),
    "lion-head loop3": ("lion-head.off", 3),  # 1 067 136 faces
}


def timed(cmd, cwd=None):
    """Runs cmd under /usr/bin/time: (stdout, stderr, (wall, CPU) seconds, peak RSS MB)."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as t:
        p = subprocess.run(["/usr/bin/time", "-f", "%e %U %S %M", "-o", t.name] + cmd, cwd=cwd,
                           capture_output=True, text=True)
        wall, user, system, rss_kb = t.read().split()[-4:]
    if p.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(cmd), p.returncode,
                                                  p.stderr.strip()[-400:]))
    return p.stdout, p.stderr, (float(wall), float(user) + float(system)), float(rss_kb) / 1024.0


def has_unwrap(binary):
    p = subprocess.run([binary, "unwrap", "--help"], capture_output=True, text=True)
    return p.returncode == 0 and "placeholder" not in (p.stdout + p.stderr).lower()


def run_mercator(binary, mesh, out, unwrap):
    report = out + ".json"
    cmd = [binary, "unwrap" if unwrap else "atlas", mesh, "-o", out, "--report", report]
    _, _, wall, rss = timed(cmd)
    with open(report) as f:
        seconds = json.load(f)["seconds"]["total"]
    return seconds, wall, rss


def run_xatlas(mesh, out):
    stdout, _, wall, rss = timed(["node", os.path.join(HERE, "xatlas", "run_xatlas.js"), mesh, out])
    return json.loads(stdout.strip().splitlines()[-1])["seconds"], wall, rss


def run_blender(mesh, out):
    stdout, _, wall, rss = timed(["blender", "-b", "--factory-startup", "--python",
                                  os.path.join(HERE, "unwrap_blender.py"), "--", mesh, out])
    line = [l for l in stdout.splitlines() if l.startswith("unwrap_blender: ")][-1]
    return json.loads(line[len("unwrap_blender: "):])["seconds"], wall, rss


def metrics(binary, obj):
    p = subprocess.run([binary, "metrics", obj, "--json"], capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("metrics %s failed: %s" % (obj, p.stderr.strip()))
    return json.loads(p.stdout)


def prepare(binary, name, out_dir):
    file, levels = MESHES[name]
    src = os.path.join(DATA, file)
    if levels == 0:
        return src
    dst = os.path.join(out_dir, "%s-loop%d.off" % (file[:-4], levels))
    if not os.path.exists(dst):
        subprocess.run([binary, "subdivide", src, "-o", dst, "--levels", str(levels)], check=True,
                       capture_output=True)
    return dst


def vertex_count(path):
    with open(path) as f:
        for line in f:
            t = line.split("#")[0].split()
            if t and t[0].upper() != "OFF":
                return int(t[0])
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin", "mercator"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench-out", "unwrap"))
    ap.add_argument("--meshes", default=",".join(m for m in MESHES if m != "lion-head loop3"))
    ap.add_argument("--tools", default="mercator,xatlas,blender")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    unwrap = has_unwrap(args.bin)
    tools = args.tools.split(",")
    if "blender" in tools and shutil.which("blender") is None:
        print("blender not found (apt install blender): skipped", file=sys.stderr)
        tools.remove("blender")
    rows = []
    for name in args.meshes.split(","):
        mesh = prepare(args.bin, name, args.out)
        for tool in tools:
            label = {"mercator": "mercator " + ("unwrap" if unwrap else "atlas"),
                     "xatlas": "xatlas-web 0.1.0", "blender": "Blender Smart UV"}[tool]
            if tool == "xatlas" and vertex_count(mesh) > 65535:
                rows.append((name, label, None, "xatlas-web takes 16-bit indices"))
                continue
            out = os.path.join(args.out, "%s-%s.obj" % (name.replace(" ", "-"), tool))
            times, walls, cpus, peak = [], [], [], 0.0
            try:
                for _ in range(args.runs):
                    if tool == "mercator":
                        s, w, m = run_mercator(args.bin, mesh, out, unwrap)
                    elif tool == "xatlas":
                        s, w, m = run_xatlas(mesh, out)
                    else:
                        s, w, m = run_blender(mesh, out)
                    times.append(s), walls.append(w[0]), cpus.append(w[1])
                    peak = max(peak, m)
                rows.append((name, label, (statistics.median(times), statistics.median(walls),
                                           statistics.median(cpus), peak, metrics(args.bin, out)),
                             ""))
            except RuntimeError as e:
                rows.append((name, label, None, str(e).splitlines()[0][:120]))
            print("done: %s / %s" % (name, label), file=sys.stderr)
    print("| mesh | tool | faces | charts | E_M mean / p99 / max | area dist. p99 | coverage | "
          "flipped | folded | overlapping chart pairs | mirrored charts | time s | process wall s | "
          "process CPU s | peak MB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, label, r, note in rows:
        if r is None:
            print("| %s | %s | %s |" % (name, label, "not run: " + note))
            continue
        s, w, cpu, peak, j = r
        m = j["metrics"]
        print("| %s | %s | %d | %d | %.3f / %.3f / %.3g | %.3f | %.1f%% | %d | %d | %d | %d | "
              "%.3f | %.2f | %.2f | %.0f |" % (
                  name, label, j["input"]["faces"], j["charts"], m["mips_energy_mean"],
                  m["mips_energy_p99"], m["mips_energy_max"], m["area_distortion_p99"],
                  100 * j["coverage"], m["flipped_triangles"], m["folded_faces"],
                  m["overlapping_charts"], m["mirrored_charts"], s, w, cpu, peak))


if __name__ == "__main__":
    main()
