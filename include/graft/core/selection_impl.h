// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for selection.h.
#pragma once

#include <graft/core/selection.h>
#include <graft/core/internal/index_maps.h>

#include <CGAL/Bbox_3.h>
#include <CGAL/Kernel_traits.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/mesh_segmentation.h>

#include <boost/property_map/property_map.hpp>

#include <cmath>
#include <limits>
#include <sstream>

namespace graft {
namespace internal {

inline std::string bbox_text(const CGAL::Bbox_3& b) {
  std::ostringstream os;
  os.precision(6);
  os << "[" << b.xmin() << "," << b.ymin() << "," << b.zmin() << "] - [" << b.xmax() << "," << b.ymax() << ","
     << b.zmax() << "]";
  return os.str();
}

// Calls f(Triangle_3) for each triangle of the fan of face `fd`.
template <class FaceGraph, class F>
void for_each_fan_triangle(const FaceGraph& mesh, typename boost::graph_traits<FaceGraph>::face_descriptor fd, F&& f) {
  using Point = typename boost::property_traits<
      typename boost::property_map<FaceGraph, CGAL::vertex_point_t>::const_type>::value_type;
  using K = typename CGAL::Kernel_traits<Point>::Kernel;
  const auto vpm = get(CGAL::vertex_point, mesh);
  const auto h0 = halfedge(fd, mesh);
  const Point& p0 = get(vpm, source(h0, mesh));
  for (auto h = next(h0, mesh); next(h, mesh) != h0; h = next(h, mesh))
    f(typename K::Triangle_3(p0, get(vpm, source(h, mesh)), get(vpm, target(h, mesh))));
}

// A readable property map of a mesh's points moved by -(cx, cy, cz), then scaled by s.
template <class FaceGraph>
struct Scaled_point_map {
  using Vpm = typename boost::property_map<FaceGraph, CGAL::vertex_point_t>::const_type;
  using key_type = typename boost::graph_traits<FaceGraph>::vertex_descriptor;
  using value_type = typename boost::property_traits<Vpm>::value_type;
  using reference = value_type;
  using category = boost::readable_property_map_tag;
  Vpm vpm;
  double cx = 0, cy = 0, cz = 0, s = 1;
  friend value_type get(const Scaled_point_map& m, key_type v) {
    const auto& p = get(m.vpm, v);
    return value_type((p.x() - m.cx) * m.s, (p.y() - m.cy) * m.s, (p.z() - m.cz) * m.s);
  }
};

}  // namespace internal

template <class FaceGraph>
std::vector<std::size_t> select_faces(const FaceGraph& mesh, const Selection& selection,
                                      const SelectionOptions& options, std::string_view what) {
  using GT = boost::graph_traits<FaceGraph>;
  using face_descriptor = typename GT::face_descriptor;
  using Point = typename boost::property_traits<
      typename boost::property_map<FaceGraph, CGAL::vertex_point_t>::const_type>::value_type;
  using K = typename CGAL::Kernel_traits<Point>::Kernel;
  const std::string name(what);
  const std::string sel = to_string(selection);

  std::vector<face_descriptor> fds(faces(mesh).begin(), faces(mesh).end());
  std::vector<std::size_t> out;
  CGAL::Bbox_3 mesh_box;
  for (auto v : vertices(mesh)) mesh_box += get(CGAL::vertex_point, mesh, v).bbox();

  if (auto* b = std::get_if<BoxSelection>(&selection)) {
    for (int i = 0; i < 3; ++i)
      if (!(b->min[i] <= b->max[i]))
        throw Error(ErrorCategory::invalid_argument,
                    "selection '" + sel + "': the box's min corner exceeds its max corner");
    const CGAL::Bbox_3 box(b->min[0], b->min[1], b->min[2], b->max[0], b->max[1], b->max[2]);
    for (std::size_t i = 0; i < fds.size(); ++i) {
      bool hit = false;
      internal::for_each_fan_triangle(mesh, fds[i], [&](const typename K::Triangle_3& t) {
        if (hit || !CGAL::do_overlap(t.bbox(), box)) return;
        if (!t.is_degenerate()) {
          hit = CGAL::do_intersect(t, box);
        } else {
          for (int e = 0; e < 3 && !hit; ++e) {
            const typename K::Segment_3 s(t[e], t[(e + 1) % 3]);
            hit = s.is_degenerate() ? CGAL::do_overlap(s.source().bbox(), box) : CGAL::do_intersect(s, box);
          }
        }
      });
      if (hit) out.push_back(i);
    }
  } else if (auto* s = std::get_if<SphereSelection>(&selection)) {
    if (!(s->radius >= 0) || !std::isfinite(s->radius))
      throw Error(ErrorCategory::invalid_argument,
                  "selection '" + sel + "': the radius must be a finite non-negative number");
    const Point c(s->centre[0], s->centre[1], s->centre[2]);
    const double r2 = s->radius * s->radius;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      bool hit = false;
      internal::for_each_fan_triangle(mesh, fds[i], [&](const typename K::Triangle_3& t) {
        if (!hit) hit = CGAL::to_double(CGAL::squared_distance(c, t)) <= r2;
      });
      if (hit) out.push_back(i);
    }
  } else if (auto* fl = std::get_if<FaceListSelection>(&selection)) {
    for (std::size_t f : fl->faces)
      if (f >= fds.size())
        throw Error(ErrorCategory::invalid_argument,
                    "selection '" + sel + "': face index " + std::to_string(f) + " is out of range: " + name + " has " +
                        std::to_string(fds.size()) + " faces",
                    "face indices count from 0 in the order of the mesh file");
    out = fl->faces;
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  } else if (auto* sg = std::get_if<SegmentSelection>(&selection)) {
    if (!CGAL::is_triangle_mesh(mesh))
      throw Error(ErrorCategory::invalid_mesh, "selection '" + sel + "': " + name + " is not a triangle mesh",
                  "segment selections need triangles; triangulate the mesh first");
    if (fds.empty()) throw Error(ErrorCategory::empty_selection, "selection '" + sel + "': " + name + " has no faces");
    // CGAL's SDF casts rays along each face's normal: a face of no area has none, and the
    // ray casting crashed on it.
    const std::size_t flat = static_cast<std::size_t>(std::count_if(fds.begin(), fds.end(), [&](face_descriptor f) {
      return CGAL::Polygon_mesh_processing::is_degenerate_triangle_face(f, mesh);
    }));
    if (flat > 0)
      throw Error(ErrorCategory::invalid_mesh,
                  "selection '" + sel + "': " + name + " has " + std::to_string(flat) +
                      " faces of no area, where the shape diameter cannot be measured",
                  "remove them first, or select by box: or sphere: instead");
    Progress progress(options.progress);
    const internal::Dense_index<FaceGraph, face_descriptor> fid(mesh, fds);
    std::vector<double> sdf(fid.size(), 0.0);
    std::vector<std::size_t> segment(fid.size(), 0);
    auto sdf_map = boost::make_iterator_property_map(sdf.begin(), fid.map());
    auto seg_map = boost::make_iterator_property_map(segment.begin(), fid.map());
    progress.report("sdf", 0.0);
    progress.throw_if_cancelled("the segment selection");
    // The diameters are normalised, so their scale does not matter; CGAL's ray casting does
    // (a mesh of size 1e149 ended in SIGFPE). Far from unit size, SDF and segmentation see the
    // points moved to the box's centre and scaled to a diagonal of 1.
    CGAL::Bbox_3 box;
    const auto vpm = get(CGAL::vertex_point, mesh);
    for (auto v : vertices(mesh)) box += get(vpm, v).bbox();
    const double diagonal = std::sqrt(CGAL::square(box.xmax() - box.xmin()) + CGAL::square(box.ymax() - box.ymin()) +
                                      CGAL::square(box.zmax() - box.zmin()));
    const bool rescale = !(diagonal >= 1e-8 && diagonal <= 1e8);
    const double scale = diagonal > 0 && std::isfinite(diagonal) ? 1 / diagonal : 1;
    const double cx = (box.xmin() + box.xmax()) / 2, cy = (box.ymin() + box.ymax()) / 2,
                 cz = (box.zmin() + box.zmax()) / 2;
    const internal::Scaled_point_map<FaceGraph> unit{vpm, cx, cy, cz, scale};
    if (rescale)
      CGAL::sdf_values(mesh, sdf_map, 2.0 / 3.0 * CGAL_PI, 25, true, unit);
    else
      CGAL::sdf_values(mesh, sdf_map);
    progress.report("sdf", 1.0);
    progress.report("segmentation", 0.0);
    progress.throw_if_cancelled("the segment selection");
    // CGAL's clustering (k-means, then expectation maximisation) looks for as many different
    // values as it has clusters, and on a shape with fewer (a tetrahedron, an octahedron, a
    // flat strip: every face the same diameter) it never stops. Clusters are capped at the
    // number of values apart by more than 1e-9 (normalised diameters lie in [0, 1]); with one,
    // the whole component is one segment.
    std::vector<double> values = sdf;
    if (std::any_of(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }))
      throw Error(ErrorCategory::invalid_mesh,
                  "selection '" + sel + "': the shape diameter of " + name + " could not be measured",
                  "the mesh may be degenerate; select by box: or sphere: instead");
    std::sort(values.begin(), values.end());
    std::size_t distinct = values.empty() ? 0 : 1;
    for (std::size_t i = 1; i < values.size(); ++i)
      if (values[i] - values[i - 1] > 1e-9) ++distinct;
    const std::size_t clusters = std::min<std::size_t>(options.segmentation_clusters, distinct);
    if (clusters >= 2 && rescale)
      CGAL::segmentation_from_sdf_values(mesh, sdf_map, seg_map, clusters, options.segmentation_smoothing, false, unit);
    else if (clusters >= 2)
      CGAL::segmentation_from_sdf_values(mesh, sdf_map, seg_map, clusters, options.segmentation_smoothing);
    progress.report("segmentation", 1.0);
    progress.throw_if_cancelled("the segment selection");

    // The face closest to the point (first one on ties, so the answer is deterministic).
    const Point p(sg->point[0], sg->point[1], sg->point[2]);
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < fds.size(); ++i) {
      internal::for_each_fan_triangle(mesh, fds[i], [&](const typename K::Triangle_3& t) {
        const double d = CGAL::to_double(CGAL::squared_distance(p, t));
        if (d < best_d) best_d = d, best = i;
      });
    }
    // The connected region of faces with the segment id of that face.
    const std::size_t id = segment[fid(fds[best])];
    std::vector<char> in(fid.size(), 0);
    std::vector<face_descriptor> stack{fds[best]};
    in[fid(fds[best])] = 1;
    while (!stack.empty()) {
      const face_descriptor f = stack.back();
      stack.pop_back();
      for (auto h : CGAL::halfedges_around_face(halfedge(f, mesh), mesh)) {
        const face_descriptor g = face(opposite(h, mesh), mesh);
        if (g == GT::null_face() || in[fid(g)] || segment[fid(g)] != id) continue;
        in[fid(g)] = 1;
        stack.push_back(g);
      }
    }
    for (std::size_t i = 0; i < fds.size(); ++i)
      if (in[fid(fds[i])]) out.push_back(i);
  }

  if (out.empty())
    throw Error(ErrorCategory::empty_selection,
                "selection '" + sel + "' selects no face of " + name + ", whose bounding box is " +
                    internal::bbox_text(mesh_box),
                "the selection is in the mesh's own coordinates; move or enlarge it");
  return out;
}

}  // namespace graft
