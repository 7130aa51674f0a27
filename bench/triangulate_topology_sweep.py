#!/usr/bin/env python3
"""Topology sweep of `mercator triangulate` (issue 19): the vertices of every mesh of a folder
(faces ignored) triangulated with no options, against the mesh's own topology.

  bench/triangulate_topology_sweep.py BUILD/bin/mercator ../shared/data/meshes [NAME ...]

Prints per mesh: expected genus / boundary loops / components (mercator info of the mesh), what
triangulate gave (topology chosen, genus, loops, components, points used of the distinct points
(duplicates merged), non-manifold edges + vertices, folded edges), the exit code and the process
CPU seconds (user + sys). The last line counts the closed and one-loop meshes that came out
wrong; meshes of several boundary loops (head, holes, pig) are not supported by triangulate (it
gives a disc or a closed surface) and are listed apart."""
import json
import os
import resource
import subprocess
import sys
import tempfile


def run(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return p, cpu


def main():
    binary, folder = sys.argv[1], sys.argv[2]
    names = sys.argv[3:] or sorted(f for f in os.listdir(folder) if f.endswith(".off"))
    print(f"{'mesh':18} {'V':>6} {'want g/b/c':>10} {'got':>6} {'g/b/c':>7} {'used':>11} "
          f"{'nm':>3} {'folds':>5} {'rc':>2} {'cpu s':>6}  ok")
    sys.stdout.flush()
    bad, supported, unsupported = 0, 0, []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            path = os.path.join(folder, name)
            info, _ = run([binary, "info", path, "--json"])
            if info.returncode != 0:
                print(f"{name:18} info failed: {info.stderr.strip()}")
                continue
            mesh = json.loads(info.stdout)
            want = (mesh["genus"], mesh["boundary_loops"]["count"]
                    if isinstance(mesh["boundary_loops"], dict) else mesh["boundary_loops"],
                    mesh["connected_components"] if "connected_components" in mesh
                    else mesh["components"])
            several_loops = want[1] > 1
            if several_loops:
                unsupported.append(name)
            else:
                supported += 1
            report = os.path.join(tmp, "r.json")
            if os.path.exists(report):
                os.remove(report)
            p, cpu = run([binary, "triangulate", path, "-o", os.path.join(tmp, "out.ply"),
                          "--report", report])
            if p.returncode != 0 or not os.path.exists(report):
                bad += not several_loops
                print(f"{name:18} {'':>6} {'%d/%d/%d' % want:>10} {'-':>6} {'-':>7} {'-':>11} "
                      f"{'-':>3} {'-':>5} {p.returncode:>2} {cpu:6.2f}  NO  "
                      f"{p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ''}")
                continue
            r = json.loads(open(report).read())
            got = (r["genus"], r["boundary_loops"], r["components"])
            nm = r["non_manifold_edges"] + r["non_manifold_vertices"]
            distinct = r["points"] - r.get("points_merged", 0)  # points_used counts merged ones once
            ok = got == want and r["points_used"] == distinct and nm == 0
            bad += not ok and not several_loops
            print(f"{name:18} {r['points']:>6} {'%d/%d/%d' % want:>10} {r['topology']:>6} "
                  f"{'%d/%d/%d' % got:>7} {'%d/%d' % (r['points_used'], distinct):>11} "
                  f"{nm:>3} {r['folded_edges']:>5} {p.returncode:>2} {cpu:6.2f}  "
                  f"{'yes' if ok else 'n/s' if several_loops else 'NO'}")
            sys.stdout.flush()
    print(f"{bad} of {supported} closed or one-loop meshes wrong; not supported (several boundary "
          f"loops, n/s): {', '.join(unsupported) or 'none'}; "
          f"load {open('/proc/loadavg').read().split()[0]}")


if __name__ == "__main__":
    main()
