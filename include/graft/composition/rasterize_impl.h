// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for rasterize.h.
#pragma once

#include <graft/composition/rasterize.h>
#include <graft/core/error.h>
#include <graft/core/internal/parallel.h>

#include <CGAL/Bbox_3.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <string>

namespace graft {
namespace internal {

inline void or_bits(std::uint8_t& target, std::uint8_t bits) {
#if defined(__GNUC__) || defined(__clang__)
  __atomic_fetch_or(&target, bits, __ATOMIC_RELAXED);  // order-independent: deterministic
#else
  target |= bits;  // sequential builds only (see rasterize_surface)
#endif
}

}  // namespace internal

template <class FaceGraph>
void rasterize_surface(const FaceGraph& mesh, const std::vector<std::size_t>& keep, std::uint8_t surface_bit,
                       std::uint8_t keep_bit, VoxelRaster& raster) {
  const VoxelGrid& g = raster.grid;
  if (raster.bits.size() != g.size())
    throw Error(ErrorCategory::invalid_argument, "rasterize_surface: the raster's bits do not match its grid");
  using GT = boost::graph_traits<FaceGraph>;
  auto vpm = get(CGAL::vertex_point, mesh);
  std::vector<std::array<Point_3, 3>> tris;
  tris.reserve(num_faces(mesh));
  for (typename GT::face_descriptor f : faces(mesh)) {
    auto h = halfedge(f, mesh);
    const auto& p = get(vpm, source(h, mesh));
    const auto& q = get(vpm, target(h, mesh));
    const auto& r = get(vpm, target(next(h, mesh), mesh));
    tris.push_back({Point_3(p.x(), p.y(), p.z()), Point_3(q.x(), q.y(), q.z()), Point_3(r.x(), r.y(), r.z())});
  }
  std::vector<char> kept(tris.size(), 0);
  for (std::size_t f : keep) {
    if (f >= tris.size())
      throw Error(ErrorCategory::invalid_argument, "rasterize_surface: keep face " + std::to_string(f) +
                                                       " is out of range (the mesh has " + std::to_string(tris.size()) +
                                                       " faces)");
    kept[f] = 1;
  }
  if (g.size() == 0) return;
  const std::array<double, 3> top = g.high();
  auto body = [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end; ++t) {
      const auto& tri = tris[t];
      const CGAL::Bbox_3 box = tri[0].bbox() + tri[1].bbox() + tri[2].bbox();
      if (box.xmax() < g.origin[0] || box.ymax() < g.origin[1] || box.zmax() < g.origin[2] || box.xmin() > top[0] ||
          box.ymin() > top[1] || box.zmin() > top[2])
        continue;
      const std::uint8_t bits = surface_bit | (kept[t] ? keep_bit : 0);
      const long x0 = g.clamped_cell(0, box.xmin()), x1 = g.clamped_cell(0, box.xmax());
      const long y0 = g.clamped_cell(1, box.ymin()), y1 = g.clamped_cell(1, box.ymax());
      const long z0 = g.clamped_cell(2, box.zmin()), z1 = g.clamped_cell(2, box.zmax());
      // A cell computed by floor() can be one off at a voxel side: widen by one and let the
      // exact test decide.
      const bool single = x0 == x1 && y0 == y1 && z0 == z1;
      const bool flat = CGAL::collinear(tri[0], tri[1], tri[2]);
      const Kernel::Triangle_3 triangle(tri[0], tri[1], tri[2]);
      for (long z = std::max(0L, z0 - 1); z <= std::min<long>(g.dims[2] - 1, z1 + 1); ++z)
        for (long y = std::max(0L, y0 - 1); y <= std::min<long>(g.dims[1] - 1, y1 + 1); ++y)
          for (long x = std::max(0L, x0 - 1); x <= std::min<long>(g.dims[0] - 1, x1 + 1); ++x) {
            const auto lo = g.low_corner(x, y, z);
            const CGAL::Bbox_3 voxel(lo[0], lo[1], lo[2], lo[0] + g.h, lo[1] + g.h, lo[2] + g.h);
            if (!CGAL::do_overlap(voxel, box)) continue;
            bool hit;
            if (single && x == x0 && y == y0 && z == z0 && lo[0] < box.xmin() && lo[1] < box.ymin() &&
                lo[2] < box.zmin() && box.xmax() < voxel.xmax() && box.ymax() < voxel.ymax() &&
                box.zmax() < voxel.zmax())
              hit = true;  // strictly inside one voxel
            else if (flat) {
              const Point_3* e[2] = {&tri[0], &tri[0]};  // the extreme points of the collinear three
              for (const auto& p : tri) {
                if (p < *e[0]) e[0] = &p;
                if (*e[1] < p) e[1] = &p;
              }
              hit = *e[0] == *e[1] ? CGAL::do_overlap(voxel, e[0]->bbox())
                                   : CGAL::do_intersect(Kernel::Segment_3(*e[0], *e[1]), voxel);
            } else
              hit = CGAL::do_intersect(triangle, voxel);
            if (hit) internal::or_bits(raster.bits[g.index(x, y, z)], bits);
          }
    }
  };
#if defined(__GNUC__) || defined(__clang__)
  internal::for_blocks(tris.size(), 256, body);
#else
  body(0, tris.size());
#endif
}

}  // namespace graft
