#!/usr/bin/python3
"""Checks a `zoomcal table export --format ulens` file without zoomcal's reader.

usage: ulens_check.py SCHEMA.json LENS.ulens ZOOMCAL TABLE.zct R0 [BOUND_PX]

- validates the file against the JSON Schema of Unreal's LensFileExchangeFormat fields
  (python3-jsonschema, Draft 7);
- parses the tables with Python's json module (rows '; ', values ', '), one row per stored
  node of the table (the axes `zoomcal table info` prints);
- at every node, compares with `zoomcal table lookup --json` (parsed with json): Cx * W = x0 and
  Cy * H = (H - 1) - y0 (OpenCV's frame, v down), Fx W / (Fy H) = fx / fy;
- honours Unreal's convention (SphericalLensDistortionModelHandler::ComputeDistortedUV): the
  spherical parameters map the undistorted normalised point X (the ray's tangent) to the
  distorted one, X_d = X (1 + K1 r^2 + K2 r^4 + K3 r^6) + (2 P1 x y + P2 (r^2 + 2 x^2),
  P1 (r^2 + 2 y^2) + 2 P2 x y), UV_d = X_d FxFy + CxCy: on a 31 x 23 grid of observed pixels
  (corners included), zoomcal's ray of each pixel (docs/model.md: ideal = observed - d(observed))
  through Unreal's model must land on the pixel within BOUND_PX (default 0.05), and with the
  parameters' signs reversed (the other direction, to first order) it must not.
"""
import json
import subprocess
import sys

import jsonschema


def fail(msg):
    print("ulens_check: FAIL: " + msg)
    sys.exit(1)


def table(doc, name):
    for t in doc["cameraParameterTables"]:
        if t["parameterName"] == name:
            header = [h.strip() for h in t["header"].split(",")]
            rows = []
            for r in t["data"].split(";"):
                vals = [float(v) for v in r.split(",")]
                if len(vals) != len(header):
                    fail("%s: a row of %d values for %d headers" % (name, len(vals), len(header)))
                rows.append(dict(zip(header, vals)))
            return rows
    fail("no table " + name)


def zoomcal_ideal(c, r0, x, y):
    """docs/model.md: observed (x, y), frame y up -> ideal."""
    xt, yt = x - c["x0"], y - c["y0"]
    r2 = xt * xt + yt * yt
    q = r2 / (r0 * r0)
    rad = c.get("a1", 0) * (q - 1) + c.get("a2", 0) * (q * q - 1) + c.get("a3", 0) * (q ** 3 - 1)
    p1, p2, p3 = c.get("p1", 0), c.get("p2", 0), c.get("p3", 0)
    dx = xt * rad + (p1 * (r2 + 2 * xt * xt) + 2 * p2 * xt * yt) * (1 + p3 * r2)
    dy = yt * rad + (p2 * (r2 + 2 * yt * yt) + 2 * p1 * xt * yt) * (1 + p3 * r2)
    return x - dx, y - dy


def unreal_distorted_uv(X, Y, fxfy, cxcy, k):
    K1, K2, K3, P1, P2 = k
    r2 = X * X + Y * Y
    radial = 1 + K1 * r2 + K2 * r2 * r2 + K3 * r2 ** 3
    tx = P2 * (r2 + 2 * X * X) + 2 * P1 * X * Y
    ty = P1 * (r2 + 2 * Y * Y) + 2 * P2 * X * Y
    return (X * radial + tx) * fxfy[0] + cxcy[0], (Y * radial + ty) * fxfy[1] + cxcy[1]


def main():
    schema_path, path, zc, zct, r0 = sys.argv[1:6]
    bound = float(sys.argv[6]) if len(sys.argv) > 6 else 0.05
    r0 = float(r0)
    schema = json.load(open(schema_path))
    jsonschema.Draft7Validator.check_schema(schema)
    doc = json.load(open(path))
    errors = sorted(jsonschema.Draft7Validator(schema).iter_errors(doc), key=str)
    if errors:
        fail("%s does not validate: %s" % (path, errors[0].message))
    W, H = doc["imageDimensions"]["width"], doc["imageDimensions"]["height"]
    info = subprocess.run([zc, "table", "info", zct], check=True, capture_output=True, text=True).stdout
    axes = {}
    for line in info.splitlines():
        for a in ("zoom", "focus"):
            if line.startswith(a + ": "):
                axes[a] = [float(v) for v in line.split()[1:]]
    fl, ic, dt = table(doc, "FocalLengthTable"), table(doc, "ImageCenterTable"), table(doc, "DistortionTable")
    keys = sorted((r["FocusEncoder"], r["ZoomEncoder"]) for r in fl)
    want = sorted((f, z) for f in axes["focus"] for z in axes["zoom"])
    if len(keys) != len(want) or any(abs(a[0] - b[0]) > 1e-6 * max(1, abs(b[0])) or
                                     abs(a[1] - b[1]) > 1e-6 * max(1, abs(b[1])) for a, b in zip(keys, want)):
        fail("the rows are not the table's nodes")
    worst, worst_reversed_wide = 0.0, None
    for f_row, c_row, d_row in zip(fl, ic, dt):
        focus, zoom = f_row["FocusEncoder"], f_row["ZoomEncoder"]
        if (c_row["FocusEncoder"], c_row["ZoomEncoder"]) != (focus, zoom) or \
                (d_row["FocusEncoder"], d_row["ZoomEncoder"]) != (focus, zoom):
            fail("the tables' rows are not in the same order")
        out = subprocess.run([zc, "table", "lookup", zct, "--zoom", repr(zoom), "--focus", repr(focus), "--json"],
                             check=True, capture_output=True, text=True).stdout
        c = json.loads(out)["channels"]
        c.setdefault("fy", c["fx"])
        if "cv_fx" in c and "cv_k4_px" not in c:
            # The table's own OpenCV re-adjustment (zoomcal grid --image-size), its terms stored in
            # pixel units (docs/formats.md: k_i = cv_ki_px fx^(2i), p = cv_p_px fx): exported as is.
            got = [f_row["Fx"] * W, f_row["Fy"] * H, c_row["Cx"] * W, c_row["Cy"] * H] + \
                  [d_row[n] for n in ("K1", "K2", "K3", "P1", "P2")]
            fx = c["cv_fx"]
            want = [c[n] for n in ("cv_fx", "cv_fy", "cv_cx", "cv_cy")] + \
                   [c["cv_k1_px"] * fx ** 2, c["cv_k2_px"] * fx ** 4, c["cv_k3_px"] * fx ** 6,
                    c["cv_p1_px"] * fx, c["cv_p2_px"] * fx]
            for g, w in zip(got, want):
                if abs(g - w) > 1e-8 * max(1.0, abs(w)):  # %.9g in the file
                    fail("at zoom %g focus %g the file has %r where the table's cv_* channel is %r" % (zoom, focus, g, w))
            continue
        cx, cy = c["x0"], (H - 1) - c["y0"]
        # %.9g in the file: relative 1e-8 of the normalised value.
        if abs(c_row["Cx"] * W - cx) > 1e-5 or abs(c_row["Cy"] * H - cy) > 1e-5:
            fail("image centre at zoom %g focus %g: %g, %g px, zoomcal %g, %g" %
                 (zoom, focus, c_row["Cx"] * W, c_row["Cy"] * H, cx, cy))
        if abs((f_row["Fx"] * W) / (f_row["Fy"] * H) - c["fx"] / c["fy"]) > 1e-7:
            fail("Fx/Fy at zoom %g focus %g is not zoomcal's fx/fy" % (zoom, focus))
        k = [d_row[n] for n in ("K1", "K2", "K3", "P1", "P2")]
        node_worst, reversed_worst = 0.0, 0.0
        for j in range(23):
            for i in range(31):
                u, v = (W - 1) * i / 30, (H - 1) * j / 22
                xi, yi = zoomcal_ideal(c, r0, u, (H - 1) - v)
                X, Y = (xi - c["x0"]) / c["fx"], (((H - 1) - yi) - cy) / c["fy"]
                for sign in (1, -1):
                    ud, vd = unreal_distorted_uv(X, Y, (f_row["Fx"], f_row["Fy"]), (c_row["Cx"], c_row["Cy"]),
                                                 [sign * x for x in k])
                    e = ((ud * W - u) ** 2 + (vd * H - v) ** 2) ** 0.5
                    if sign > 0:
                        node_worst = max(node_worst, e)
                    else:
                        reversed_worst = max(reversed_worst, e)
        if node_worst > bound:
            fail("at zoom %g focus %g Unreal's model is %.4f px from zoomcal's (> %g)" % (zoom, focus, node_worst, bound))
        if zoom == axes["zoom"][0]:
            worst_reversed_wide = reversed_worst if worst_reversed_wide is None else max(worst_reversed_wide,
                                                                                       reversed_worst)
        worst = max(worst, node_worst)
    if worst_reversed_wide is None:
        print("ulens_check: %d nodes valid against the schema; every value equals the table's cv_* channels" % len(fl))
        return
    if not worst_reversed_wide > 10 * bound:
        fail("the reversed distortion is as close (%.4f px): the check cannot see the direction" % worst_reversed_wide)
    print("ulens_check: %d nodes valid against the schema; Unreal's model within %.5f px of zoomcal's "
          "(reversed direction: %.3f px at the wide end)" % (len(fl), worst, worst_reversed_wide))


main()
