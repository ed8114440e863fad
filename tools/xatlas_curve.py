#!/usr/bin/env python3
"""xatlas at several chart budgets, for `flatcut evaluate`'s curve of worst
edge_max against pieces: one JSON line per run with the chart count and the
figures of ../shared/bench/peer_flatten.py (same metrics code, imported).

usage: xatlas_curve.py PEER_BENCH_DIR MESH [PIECES ...]
  PEER_BENCH_DIR  the folder of peer_flatten.py (its load/metrics are reused)
  PIECES          chart budgets (default 1 2 4 8 16 32 64): each run caps a
                  chart's area at the mesh's area / PIECES (ChartOptions
                  .max_chart_area) and lets charts grow otherwise (max_cost
                  64), so xatlas makes about that many charts or more
Flipped triangles are counted as peer_flatten.py counts them: a chart
mirrored as a whole is still a usable pattern, so only triangles against
their chart's majority orientation count.
"""
import json
import sys
import time

import numpy as np


def main(argv):
    bench, mesh, budgets = argv[0], argv[1], [int(c) for c in argv[2:]]
    if not budgets:
        budgets = [1, 2, 4, 8, 16, 32, 64]
    sys.path.insert(0, bench)
    import igl
    import xatlas
    from peer_flatten import load, metrics

    V, F = load(mesh)
    area = 0.5 * igl.doublearea(V, F).sum()
    for k in budgets:
        atlas = xatlas.Atlas()
        atlas.add_mesh(V.astype(np.float32), F.astype(np.uint32))
        co = xatlas.ChartOptions()
        co.max_cost = 64.0
        co.max_chart_area = float(area / k) if k > 1 else 0.0
        t = time.perf_counter()
        atlas.generate(chart_options=co)
        ms = (time.perf_counter() - t) * 1e3
        vmap, idx, uv = atlas[0]
        V2, F2 = V[vmap], idx.astype(np.int64)
        uv = uv.astype(float) * [atlas.width, atlas.height]
        a3 = igl.doublearea(V2, F2).sum()
        a2 = np.abs(igl.doublearea(uv, F2)).sum()
        uv = uv * np.sqrt(a3 / a2)
        m = metrics(V2, F2, uv)
        _, chart_of_vertex = atlas.get_mesh_vertex_assignment(0)
        chart = chart_of_vertex[F2[:, 0]].astype(np.int64)
        n = atlas.chart_count
        chart[(chart < 0) | (chart >= n)] = n
        P, Q = uv[F2[:, 1]] - uv[F2[:, 0]], uv[F2[:, 2]] - uv[F2[:, 0]]
        neg = (P[:, 0] * Q[:, 1] - P[:, 1] * Q[:, 0]) < 0
        n_neg = np.bincount(chart, weights=neg, minlength=n + 1)
        n_all = np.bincount(chart, minlength=n + 1)
        m["flipped"] = int(np.minimum(n_neg, n_all - n_neg).sum())
        print(json.dumps({"mesh": mesh.rsplit("/", 1)[-1], "budget": k,
                          "charts": atlas.chart_count, "ms": round(ms, 1), **m}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
