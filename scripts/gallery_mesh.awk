# SPDX-License-Identifier: GPL-3.0-or-later
# Small OFF edits for the gallery scenes (scripts/gallery.sh), in plain POSIX awk:
#
#   awk -v op=keep -v where=SHAPES -f gallery_mesh.awk in.off > part.off
#       the faces whose centroid lies in one of SHAPES (a part with open borders);
#   awk -v op=drop -v where=SHAPES -f gallery_mesh.awk in.off > holed.off
#       the other faces (the mesh with holes where SHAPES are);
#   awk -v op=dent -v where=sphere:x,y,z,r -v by=dx,dy,dz -f gallery_mesh.awk in.off > flawed.off
#       every vertex in the ball moved by (dx,dy,dz) times (1 - (d/r)^2): a dent or a bump;
#   awk -v op=end -v where=SHAPES -f gallery_mesh.awk part.off
#       prints "cx cy cz r ox oy oz n": the centroid of the border vertices in SHAPES, their
#       mean distance from it, the unit direction from the part's centroid to them (out of the
#       part) and their count: where a part's open end is, to place another part on it;
#   awk -v op=paste -v host="END" -v guest="END" -v push=f -f gallery_mesh.awk /dev/null
#       prints the transform (matrix:...) that scales the guest's end to the host's radius,
#       turns its out direction against the host's and puts it f host radii inside the host's
#       end: a loose drag of the guest onto the host (the SnapPaste figures' placements).
#
# SHAPES: shapes joined by ';': box:x0,y0,z0,x1,y1,z1 | sphere:x,y,z,r | half:nx,ny,nz,d (the
# side n.p > d). Only the referenced vertices are written, renumbered in their order.
BEGIN {
  if (op == "paste") { paste(); exit 0 }
  ns = split(where, shape, ";")
  for (s = 1; s <= ns; ++s) {
    c = index(shape[s], ":")
    kind[s] = substr(shape[s], 1, c - 1)
    na[s] = split(substr(shape[s], c + 1), tmp, ",")
    for (i = 1; i <= na[s]; ++i) arg[s, i] = tmp[i] + 0
  }
  if (op == "dent") split(by, dv, ",")
  k = 0
}
{ sub(/#.*/, "") }
NF > 0 { line_[++k] = $0 }
function paste(    h, g, s, u, w, c, d, k, vx, vy, vz, R, i, j, tx, ty, tz, m) {
  split(host, h, " "); split(guest, g, " ")
  s = h[4] / g[4]
  # rotation taking u = guest out onto w = -host out (Rodrigues; u = -w is not needed here)
  u[1] = g[5]; u[2] = g[6]; u[3] = g[7]; w[1] = -h[5]; w[2] = -h[6]; w[3] = -h[7]
  vx = u[2] * w[3] - u[3] * w[2]; vy = u[3] * w[1] - u[1] * w[3]; vz = u[1] * w[2] - u[2] * w[1]
  c = u[1] * w[1] + u[2] * w[2] + u[3] * w[3]; k = 1 / (1 + c)
  R[1, 1] = 1 - k * (vy * vy + vz * vz); R[1, 2] = -vz + k * vx * vy; R[1, 3] = vy + k * vx * vz
  R[2, 1] = vz + k * vx * vy; R[2, 2] = 1 - k * (vx * vx + vz * vz); R[2, 3] = -vx + k * vy * vz
  R[3, 1] = -vy + k * vx * vz; R[3, 2] = vx + k * vy * vz; R[3, 3] = 1 - k * (vx * vx + vy * vy)
  # target: the host's end pushed inside; t = target - s R guest_centre
  for (i = 1; i <= 3; ++i) {
    d = h[i] - push * h[4] * h[4 + i]
    for (j = 1; j <= 3; ++j) d -= s * R[i, j] * g[j]
    T[i] = d
  }
  m = "matrix:"
  for (i = 1; i <= 3; ++i) for (j = 1; j <= 4; ++j)
    m = m sprintf("%s%.9g", (i == 1 && j == 1) ? "" : ",", j < 4 ? s * R[i, j] : T[i])
  print m
}
function inside(x, y, z,    s, d) {
  for (s = 1; s <= ns; ++s) {
    if (kind[s] == "box") {
      if (x >= arg[s, 1] && y >= arg[s, 2] && z >= arg[s, 3] && x <= arg[s, 4] && y <= arg[s, 5] && z <= arg[s, 6]) return 1
    } else if (kind[s] == "sphere") {
      d = (x - arg[s, 1]) ^ 2 + (y - arg[s, 2]) ^ 2 + (z - arg[s, 3]) ^ 2
      if (d <= arg[s, 4] ^ 2) return 1
    } else if (kind[s] == "half") {
      if (x * arg[s, 1] + y * arg[s, 2] + z * arg[s, 3] > arg[s, 4]) return 1
    } else {
      print "gallery_mesh.awk: unknown shape " kind[s] > "/dev/stderr"; exit 2
    }
  }
  return 0
}
END {
  if (op == "paste") exit 0
  # header: "OFF" alone or followed by the counts; then one vertex, then one face per line
  p = 1; nt = split(line_[1], t)
  if (t[1] ~ /OFF$/) { if (nt >= 3) { nv = t[2]; nf = t[3]; p = 2 } else { split(line_[2], t); nv = t[1]; nf = t[2]; p = 3 } }
  else { nv = t[1]; nf = t[2]; p = 2 }
  for (v = 0; v < nv; ++v) { split(line_[p++], t); X[v] = t[1]; Y[v] = t[2]; Z[v] = t[3] }
  for (f = 0; f < nf; ++f) {
    split(line_[p++], t); deg[f] = t[1]  # per-face colours after the indices are dropped
    for (i = 1; i <= deg[f]; ++i) F[f, i] = t[i + 1]
  }
  if (op == "end") {
    for (f = 0; f < nf; ++f) for (i = 1; i <= deg[f]; ++i) {
      a = F[f, i]; b = F[f, i % deg[f] + 1]
      key = a < b ? a " " b : b " " a
      ++uses[key]
    }
    for (key in uses) if (uses[key] == 1) { split(key, t, " "); border[t[1]] = 1; border[t[2]] = 1 }
    n = 0; cx = 0; cy = 0; cz = 0
    for (v in border) if (inside(X[v], Y[v], Z[v])) { sel[v] = 1; ++n; cx += X[v]; cy += Y[v]; cz += Z[v] }
    if (n == 0) { print "gallery_mesh.awk: no border vertex there" > "/dev/stderr"; exit 2 }
    cx /= n; cy /= n; cz /= n; r = 0
    for (v in sel) r += sqrt((X[v] - cx) ^ 2 + (Y[v] - cy) ^ 2 + (Z[v] - cz) ^ 2)
    ax = 0; ay = 0; az = 0
    for (v = 0; v < nv; ++v) { ax += X[v]; ay += Y[v]; az += Z[v] }
    ox = cx - ax / nv; oy = cy - ay / nv; oz = cz - az / nv; ol = sqrt(ox * ox + oy * oy + oz * oz)
    printf "%.6g %.6g %.6g %.6g %.6g %.6g %.6g %d\n", cx, cy, cz, r / n, ox / ol, oy / ol, oz / ol, n
    exit 0
  }
  if (op == "dent") {
    r = arg[1, 4]
    print "OFF"; print nv, nf, 0
    for (v = 0; v < nv; ++v) {
      d2 = ((X[v] - arg[1, 1]) ^ 2 + (Y[v] - arg[1, 2]) ^ 2 + (Z[v] - arg[1, 3]) ^ 2) / (r * r)
      w = d2 < 1 ? 1 - d2 : 0
      printf "%.9g %.9g %.9g\n", X[v] + w * dv[1], Y[v] + w * dv[2], Z[v] + w * dv[3]
    }
    for (f = 0; f < nf; ++f) {
      line = deg[f]
      for (i = 1; i <= deg[f]; ++i) line = line " " F[f, i]
      print line
    }
    exit 0
  }
  want = (op == "keep")
  kept = 0; used = 0
  for (f = 0; f < nf; ++f) {
    cx = 0; cy = 0; cz = 0
    for (i = 1; i <= deg[f]; ++i) { cx += X[F[f, i]]; cy += Y[F[f, i]]; cz += Z[F[f, i]] }
    cx /= deg[f]; cy /= deg[f]; cz /= deg[f]
    if (inside(cx, cy, cz) == want) {
      keepf[f] = 1; ++kept
      for (i = 1; i <= deg[f]; ++i) if (!((F[f, i]) in id)) { id[F[f, i]] = used; order[used] = F[f, i]; ++used }
    }
  }
  print "OFF"; print used, kept, 0
  for (u = 0; u < used; ++u) printf "%s %s %s\n", X[order[u]], Y[order[u]], Z[order[u]]
  for (f = 0; f < nf; ++f) if (f in keepf) {
    line = deg[f]
    for (i = 1; i <= deg[f]; ++i) line = line " " id[F[f, i]]
    print line
  }
}
