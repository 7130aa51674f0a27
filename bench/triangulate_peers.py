#!/usr/bin/python3
"""Open3D ball pivoting, the peer of bench_triangulate (Debian python3-open3d). The normals it
needs are estimated from the 10 nearest points and oriented consistently (tangent-plane MST)
inside the timed part, since mercator needs none; radii 1.5, 3 and 6 times the mean distance to
the nearest point (Open3D's tutorial recipe scaled to the cloud). Prints the median seconds of
`runs`, the peak resident memory (MB) of the work itself (the interpreter with Open3D loaded
and the cloud read are the baseline subtracted) and the median CPU seconds; writes the first run's triangles as PLY.
Usage: triangulate_peers.py CLOUD.xyz OUT.ply [runs=3]"""
import resource
import statistics
import sys
import time

import numpy as np
import open3d as o3d


def peak_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def ball_pivoting(points):
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(10))
    cloud.orient_normals_consistent_tangent_plane(10)
    spacing = float(np.mean(cloud.compute_nearest_neighbor_distance()))
    radii = o3d.utility.DoubleVector([1.5 * spacing, 3.0 * spacing, 6.0 * spacing])
    return o3d.geometry.TriangleMesh.create_from_point_cloud_ball_pivoting(cloud, radii)


def main():
    path, out = sys.argv[1], sys.argv[2]
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    points = np.loadtxt(path, usecols=(0, 1, 2))
    baseline = peak_mb()
    times, cpu, first = [], [], None
    for _ in range(runs):
        start, start_cpu = time.perf_counter(), time.process_time()
        mesh = ball_pivoting(points)
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
        if first is None:
            first = mesh
    # vertices as given (no cleanup), so vertex i is point i
    o3d.io.write_triangle_mesh(out, first, write_ascii=False)
    print(statistics.median(times), max(0.0, peak_mb() - baseline), statistics.median(cpu))


if __name__ == "__main__":
    main()
