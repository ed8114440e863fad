"""Sparrow on the pieces `benches/nest.rs` exports (FLATCUT_NEST_EXPORT=DIR),
for issue 16's table: the same pieces, sheet width and spacing, free
rotation, sparrow's own shape preprocessing (0.1 % simplification, narrow
concavities closed at 1 %), WORKERS worker threads (default 1; flatcut's
search runs one start per core, two at most), for SECONDS seconds (integer:
spyrrow takes whole seconds). The used length
is measured as flatcut measures its nest: the end of the last piece plus the
spacing; utilisation is the pieces' area over width × length.

Sparrow is not on crates.io; its Python binding spyrrow (PyPI) bundles it:
    python3 -m venv /tmp/spyrrow && /tmp/spyrrow/bin/pip install spyrrow
    /tmp/spyrrow/bin/python benches/nest_sparrow.py DIR SECONDS [WORKERS]
"""
import json
import math
import sys
import time
from pathlib import Path

import spyrrow


def area(pts):
    return abs(sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(pts, pts[1:] + pts[:1]))) / 2


def main():
    folder, seconds = Path(sys.argv[1]), int(sys.argv[2])
    workers = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    print("job\tpieces\tsheet_mm\tsparrow_util\tsparrow_s\tlength_mm\tspyrrow")
    for f in sorted(folder.glob("*.json")):
        job = json.loads(f.read_text())
        width, spacing, pieces = job["sheet_width_mm"], job["spacing_mm"], job["pieces"]
        items = [
            spyrrow.Item(str(k), [tuple(p) for p in outline], demand=1, allowed_orientations=None)
            for k, outline in enumerate(pieces)
        ]
        instance = spyrrow.StripPackingInstance(job["job"], strip_height=width, items=items)
        config = spyrrow.StripPackingConfig(
            total_computation_time=seconds,
            min_items_separation=spacing,
            num_workers=workers,
            seed=0,
            poly_simpl_tolerance=0.001,
            narrow_concavity_cutoff=(0.01, 0.01),
        )
        start = time.perf_counter()
        solution = instance.solve(config)
        took = time.perf_counter() - start
        end = 0.0
        for placed in solution.placed_items:
            r = math.radians(placed.rotation)
            c, s = math.cos(r), math.sin(r)
            tx, ty = placed.translation
            for x, y in pieces[int(placed.id)]:
                if placed.reflected:
                    y = -y
                end = max(end, c * x - s * y + tx)
        length = end + spacing
        util = sum(area(p) for p in pieces) / (width * length)
        print(f"{job['job']}\t{len(pieces)}\t{width}\t{util:.3f}\t{took:.2f}\t{length:.1f}\t{spyrrow.__version__}")


main()
