// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for min_cut.h: an implicit N6 grid graph modelling the Boost.Graph concepts
// Boykov-Kolmogorov needs (VertexList, EdgeList, Incidence), with its property maps on flat
// arrays. Compiled once into graft::instances (src/instances/composition.cpp).
#pragma once

#include <graft/composition/min_cut.h>
#include <graft/core/error.h>
#include <graft/core/internal/parallel.h>

#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/graph_traits.hpp>
#include <boost/graph/properties.hpp>
#include <boost/iterator/counting_iterator.hpp>
#include <boost/property_map/property_map.hpp>

#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <string>

#if defined(__GNUC__) || defined(__clang__)
#define GRAFT_HOT_INLINE inline __attribute__((always_inline))
#else
#define GRAFT_HOT_INLINE inline
#endif

namespace graft {
namespace internal {

// The forward-iterator typedefs and derived operators of an iterator over arc ids.
template <class D>
struct ArcIteratorBase {
  using iterator_category = std::forward_iterator_tag;
  using value_type = std::uint32_t;
  using difference_type = std::ptrdiff_t;
  using pointer = const std::uint32_t*;
  using reference = std::uint32_t;
  D operator++(int) {
    D t = static_cast<D&>(*this);
    ++static_cast<D&>(*this);
    return t;
  }
  friend bool operator!=(const D& a, const D& b) { return !(a == b); }
};

// Vertices: voxels 0..n-1, then the source n and the sink n+1.
// Arcs: 8 ids per voxel v: v*8+d, d = 0..5 the arcs to the -x,+x,-y,+y,-z,+z neighbours,
// d = 6 the arc from v to its terminal, d = 7 the arc from its terminal to v (a voxel has a
// terminal when it is constrained: keep_a -> source, keep_b -> sink; never both).
class VoxelFlowGraph {
 public:
  using vertex_descriptor = std::uint32_t;
  using edge_descriptor = std::uint32_t;
  using directed_category = boost::directed_tag;
  using edge_parallel_category = boost::allow_parallel_edge_tag;
  struct traversal_category : boost::incidence_graph_tag, boost::vertex_list_graph_tag, boost::edge_list_graph_tag {};
  using vertices_size_type = std::uint32_t;
  using edges_size_type = std::uint64_t;
  using degree_size_type = std::uint32_t;
  static vertex_descriptor null_vertex() { return std::numeric_limits<std::uint32_t>::max(); }

  // Out-arcs of one vertex: a bit mask of d for a voxel, or a list of voxels for a terminal.
  class out_edge_iterator : public ArcIteratorBase<out_edge_iterator> {
   public:
    using ArcIteratorBase<out_edge_iterator>::operator++;
    out_edge_iterator() = default;
    out_edge_iterator(std::uint32_t base, unsigned mask, const std::uint32_t* list)
        : base_(base), mask_(mask), list_(list) {}
    edge_descriptor operator*() const {
      return list_ ? *list_ * 8u + 7u : base_ + static_cast<std::uint32_t>(__builtin_ctz(mask_));
    }
    out_edge_iterator& operator++() {
      if (list_)
        ++list_;
      else
        mask_ &= mask_ - 1;
      return *this;
    }
    bool operator==(const out_edge_iterator& o) const { return mask_ == o.mask_ && list_ == o.list_; }

   private:
    std::uint32_t base_ = 0;
    unsigned mask_ = 0;
    const std::uint32_t* list_ = nullptr;
  };

  // Every arc: per voxel its out-arcs and the arc from its terminal (d = 7).
  class edge_iterator : public ArcIteratorBase<edge_iterator> {
   public:
    using ArcIteratorBase<edge_iterator>::operator++;
    edge_iterator() = default;
    edge_iterator(const VoxelFlowGraph* g, std::uint32_t v) : g_(g), v_(v) { settle(); }
    edge_descriptor operator*() const { return v_ * 8u + static_cast<std::uint32_t>(__builtin_ctz(mask_)); }
    edge_iterator& operator++() {
      mask_ &= mask_ - 1;
      if (!mask_) ++v_, settle();
      return *this;
    }
    bool operator==(const edge_iterator& o) const { return v_ == o.v_ && mask_ == o.mask_; }

   private:
    void settle() {
      for (; v_ < g_->n_; ++v_) {
        mask_ = g_->arc_mask(v_) | (g_->terminal(v_) != null_vertex() ? 0x80u : 0u);
        if (mask_) return;
      }
      mask_ = 0;
    }
    const VoxelFlowGraph* g_ = nullptr;
    std::uint32_t v_ = 0;
    unsigned mask_ = 0;
  };

  using vertex_iterator = boost::counting_iterator<std::uint32_t>;

  VoxelFlowGraph(const VoxelRaster& r) : bits_(r.bits.data()) {
    nx_ = r.grid.dims[0], ny_ = r.grid.dims[1], nz_ = r.grid.dims[2];
    n_ = static_cast<std::uint32_t>(r.grid.size());
    stride_ = {1u, nx_, nx_ * ny_};
    for (std::uint32_t v = 0; v < n_; ++v) {
      if (bits_[v] & voxel_keep_a) sources_.push_back(v);
      if (bits_[v] & voxel_keep_b) sinks_.push_back(v);
    }
  }

  // Sparse: the nodes are a subset of the voxels; nbr holds 6 neighbour ids per node (none
  // for no neighbour), bits one byte per node.
  VoxelFlowGraph(const std::vector<std::uint8_t>& node_bits, const std::vector<std::uint32_t>& nbr)
      : bits_(node_bits.data()), nbr_(nbr.data()) {
    n_ = static_cast<std::uint32_t>(node_bits.size());
    for (std::uint32_t v = 0; v < n_; ++v) {
      if (bits_[v] & voxel_keep_a) sources_.push_back(v);
      if (bits_[v] & voxel_keep_b) sinks_.push_back(v);
      for (int d = 0; d < 6; ++d) inner_arcs_ += nbr_[v * 6u + d] != null_vertex();
    }
  }

  std::uint32_t voxels() const { return n_; }
  std::uint32_t source_vertex() const { return n_; }
  std::uint32_t sink_vertex() const { return n_ + 1; }
  std::uint32_t stride(int axis) const { return stride_[axis]; }

  // The terminal a voxel is tied to, or null_vertex().
  std::uint32_t terminal(std::uint32_t v) const {
    const std::uint8_t b = bits_[v];
    return (b & voxel_keep_a) ? n_ : (b & voxel_keep_b) ? n_ + 1 : null_vertex();
  }
  // Bits d = 0..6 of the arcs leaving voxel v.
  unsigned arc_mask(std::uint32_t v) const {
    if (nbr_) {
      unsigned m = terminal(v) != null_vertex() ? 64u : 0u;
      for (unsigned d = 0; d < 6; ++d) m |= nbr_[v * 6u + d] != null_vertex() ? 1u << d : 0u;
      return m;
    }
    const std::uint32_t x = v % nx_, yz = v / nx_, y = yz % ny_, z = yz / ny_;
    unsigned m = 0;
    if (x > 0) m |= 1u;
    if (x + 1 < nx_) m |= 2u;
    if (y > 0) m |= 4u;
    if (y + 1 < ny_) m |= 8u;
    if (z > 0) m |= 16u;
    if (z + 1 < nz_) m |= 32u;
    if (terminal(v) != null_vertex()) m |= 64u;
    return m;
  }
  std::uint32_t neighbour(std::uint32_t v, unsigned d) const {
    if (nbr_) return nbr_[v * 6u + d];
    return d & 1u ? v + stride_[d >> 1] : v - stride_[d >> 1];
  }
  std::uint32_t arc_source(edge_descriptor e) const {
    const std::uint32_t v = e >> 3;
    return (e & 7u) == 7u ? terminal(v) : v;
  }
  std::uint32_t arc_target(edge_descriptor e) const {
    const std::uint32_t v = e >> 3, d = e & 7u;
    return d < 6 ? neighbour(v, d) : d == 6 ? terminal(v) : v;
  }
  std::pair<out_edge_iterator, out_edge_iterator> out_arcs(std::uint32_t v) const {
    if (v < n_) return {out_edge_iterator(v * 8u, arc_mask(v), nullptr), out_edge_iterator(v * 8u, 0, nullptr)};
    const auto& list = v == n_ ? sources_ : sinks_;
    return {out_edge_iterator(0, 0, list.data()), out_edge_iterator(0, 0, list.data() + list.size())};
  }
  std::uint32_t degree(std::uint32_t v) const {
    if (v < n_) return static_cast<std::uint32_t>(__builtin_popcount(arc_mask(v)));
    return static_cast<std::uint32_t>((v == n_ ? sources_ : sinks_).size());
  }
  std::uint64_t arc_count() const {
    if (nbr_) return inner_arcs_ + 2 * (sources_.size() + sinks_.size());
    std::uint64_t inner = 2ull * ((nx_ - 1ull) * ny_ * nz_ + nx_ * (ny_ - 1ull) * nz_ + nx_ * ny_ * (nz_ - 1ull));
    return inner + 2 * (sources_.size() + sinks_.size());
  }

 private:
  friend class edge_iterator;
  const std::uint8_t* bits_;
  const std::uint32_t* nbr_ = nullptr;
  std::uint64_t inner_arcs_ = 0;
  std::uint32_t nx_ = 0, ny_ = 0, nz_ = 0, n_ = 0;
  std::array<std::uint32_t, 3> stride_{};
  std::vector<std::uint32_t> sources_, sinks_;
};

// Boost.Graph free functions, found by argument-dependent lookup.
inline std::pair<VoxelFlowGraph::vertex_iterator, VoxelFlowGraph::vertex_iterator> vertices(const VoxelFlowGraph& g) {
  return {VoxelFlowGraph::vertex_iterator(0u), VoxelFlowGraph::vertex_iterator(g.voxels() + 2u)};
}
inline std::uint32_t num_vertices(const VoxelFlowGraph& g) { return g.voxels() + 2u; }
inline std::pair<VoxelFlowGraph::edge_iterator, VoxelFlowGraph::edge_iterator> edges(const VoxelFlowGraph& g) {
  return {VoxelFlowGraph::edge_iterator(&g, 0), VoxelFlowGraph::edge_iterator(&g, g.voxels())};
}
inline std::uint64_t num_edges(const VoxelFlowGraph& g) { return g.arc_count(); }
inline std::uint32_t source(std::uint32_t e, const VoxelFlowGraph& g) { return g.arc_source(e); }
inline std::uint32_t target(std::uint32_t e, const VoxelFlowGraph& g) { return g.arc_target(e); }
inline std::pair<VoxelFlowGraph::out_edge_iterator, VoxelFlowGraph::out_edge_iterator> out_edges(
    std::uint32_t v, const VoxelFlowGraph& g) {
  return g.out_arcs(v);
}
inline std::uint32_t out_degree(std::uint32_t v, const VoxelFlowGraph& g) { return g.degree(v); }

// Capacities (read-only, computed) and residuals (one float per undirected edge).
struct VoxelCapacity {
  using key_type = std::uint32_t;
  using value_type = float;
  using reference = float;
  using category = boost::readable_property_map_tag;
  const VoxelFlowGraph* g;
  const float* dist;  // per voxel
  float voxel(std::uint32_t v) const { return dist[v]; }
  // Capacity of the undirected edge from voxel v along d (< 6).
  float edge(std::uint32_t v, unsigned d) const { return std::min(voxel(v), voxel(g->neighbour(v, d))); }
  float operator()(std::uint32_t e) const {
    const std::uint32_t v = e >> 3, d = e & 7u;
    if (d < 6) return edge(v, d);
    const bool to_sink = g->terminal(v) == g->sink_vertex();
    // v -> sink and source -> v are infinite; v -> source and sink -> v have capacity 0.
    return (d == 6) == to_sink ? std::numeric_limits<float>::infinity() : 0.0f;
  }
};
GRAFT_HOT_INLINE float get(const VoxelCapacity& c, std::uint32_t e) { return c(e); }

struct VoxelResidual {
  using key_type = std::uint32_t;
  using value_type = float;
  using reference = float;
  using category = boost::read_write_property_map_tag;
  const VoxelCapacity* cap;
  float* res;  // 3 per voxel: the residual of the arcs to +x, +y, +z
  static constexpr float tolerance = 1e-6f;
};
GRAFT_HOT_INLINE float get(const VoxelResidual& r, std::uint32_t e) {
  const std::uint32_t v = e >> 3, d = e & 7u;
  if (d >= 6) return (*r.cap)(e);  // terminal arcs: infinite ones stay infinite, the others 0
  const float c = r.cap->edge(v, d);
  float x;
  if (d & 1u)
    x = r.res[v * 3u + (d >> 1)];
  else  // the opposite arc of the neighbour's canonical one
    x = 2.0f * c - r.res[r.cap->g->neighbour(v, d) * 3u + (d >> 1)];
  return x > VoxelResidual::tolerance * c ? x : 0.0f;
}
// Boykov-Kolmogorov writes an arc and then its reverse with the change mirrored; both are one
// number here, so only writes to canonical (+x, +y, +z) arcs are kept. Writes to terminal arcs
// are dropped: an infinite arc's residual stays infinite, and the flow back into a terminal is
// never used by an augmenting path.
GRAFT_HOT_INLINE void put(const VoxelResidual& r, std::uint32_t e, float value) {
  const std::uint32_t d = e & 7u;
  if (d < 6 && (d & 1u)) r.res[(e >> 3) * 3u + (d >> 1)] = value;
}

struct VoxelReverse {
  using key_type = std::uint32_t;
  using value_type = std::uint32_t;
  using reference = std::uint32_t;
  using category = boost::readable_property_map_tag;
  const VoxelFlowGraph* g;
};
inline std::uint32_t get(const VoxelReverse& r, std::uint32_t e) {
  const std::uint32_t v = e >> 3, d = e & 7u;
  if (d < 6) return r.g->neighbour(v, d) * 8u + (d ^ 1u);
  return e ^ 1u;  // 6 <-> 7
}

// Vertex maps on narrow arrays: colour in a byte, distance and predecessor arc in 32 bits.
struct ByteColorMap {
  using key_type = std::uint32_t;
  using value_type = boost::default_color_type;
  using reference = boost::default_color_type;
  using category = boost::read_write_property_map_tag;
  std::uint8_t* c;
};
inline boost::default_color_type get(const ByteColorMap& m, std::uint32_t v) {
  return static_cast<boost::default_color_type>(m.c[v]);
}
inline void put(const ByteColorMap& m, std::uint32_t v, boost::default_color_type x) {
  m.c[v] = static_cast<std::uint8_t>(x);
}

// A voxel a cap would cross: no surface, inside exactly one of the two solids (`outside`
// from mark_outside: bit 0 outside A, bit 1 outside B).
inline bool one_solid_voxel(const VoxelRaster& raster, const std::vector<std::uint8_t>& outside, std::size_t v) {
  return !(raster.bits[v] & (voxel_a | voxel_b)) && (outside[v] == 1 || outside[v] == 2);
}

// A boundary voxel (one model's surface) with the other model's surface in one of its 26
// neighbours: a cut there leaves the two borders at most two voxels apart, a seam within a
// voxel of both models; farther, the seam is a cap that strays from both.
inline bool other_surface_beside(const VoxelRaster& raster, std::size_t v) {
  const std::uint8_t own = raster.bits[v] & (voxel_a | voxel_b);
  if (own != voxel_a && own != voxel_b) return false;
  const std::uint8_t other = own ^ (voxel_a | voxel_b);
  const VoxelGrid& g = raster.grid;
  const auto c = g.coords(v);
  long lo[3], hi[3];
  for (int k = 0; k < 3; ++k)
    lo[k] = c[k] > 0 ? -1 : 0, hi[k] = c[k] + 1 < g.dims[k] ? 1 : 0;
  const long sy = g.dims[0], sz = static_cast<long>(g.dims[0]) * g.dims[1];
  for (long dz = lo[2]; dz <= hi[2]; ++dz)
    for (long dy = lo[1]; dy <= hi[1]; ++dy)
      for (long dx = lo[0]; dx <= hi[0]; ++dx)
        if (raster.bits[static_cast<std::size_t>(static_cast<long>(v) + dx + dy * sy + dz * sz)] & other) return true;
  return false;
}

}  // namespace internal

const char* to_string(CutStatus s) noexcept {
  switch (s) {
    case CutStatus::cut:
      return "cut";
    case CutStatus::no_overlap:
      return "no_overlap";
    case CutStatus::no_keep_a:
      return "no_keep_a";
    case CutStatus::no_keep_b:
      return "no_keep_b";
    case CutStatus::conflict:
      return "conflict";
  }
  return "unknown";
}

std::vector<std::uint8_t> outside_flags(const VoxelRaster& raster) {
  std::vector<std::uint8_t> flags(raster.grid.size(), 0), of_b(raster.grid.size(), 0);
  internal::both([&] { mark_outside(raster, voxel_a, flags, 1); }, [&] { mark_outside(raster, voxel_b, of_b, 2); });
  for (std::size_t v = 0; v < flags.size(); ++v) flags[v] |= of_b[v];
  return flags;
}

KindDistances eq2_distances(std::size_t n, std::size_t k) {
  KindDistances d;
  if (k == 0 || n == 0) return {0, 1, 0};
  d.boundary = 1;
  d.intersection = 1.0 / (10.0 * static_cast<double>(k));
  d.empty = 1.0 / (100.0 * static_cast<double>(n) * static_cast<double>(k));
  return d;
}

MinCutResult min_cut(const VoxelRaster& raster, const std::vector<float>* voxel_distance, bool full_grid,
                     float cap_cost, const std::vector<std::uint8_t>* avoid) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::size_t n = raster.grid.size();
  if (raster.bits.size() != n)
    throw Error(ErrorCategory::invalid_argument, "min_cut: the raster's bits do not match its grid");
  if (n > (std::size_t(1) << 29))
    throw Error(
        ErrorCategory::resource_limit,
        "min_cut: " + std::to_string(n) + " voxels is more than the 2^29 a cut supports; use a coarser resolution");
  if (voxel_distance) {
    if (voxel_distance->size() != n)
      throw Error(ErrorCategory::invalid_argument, "min_cut: voxel_distance needs one value per voxel (" +
                                                       std::to_string(n) + "), not " +
                                                       std::to_string(voxel_distance->size()));
    for (float x : *voxel_distance)
      if (!(x >= 0) || !std::isfinite(x))
        throw Error(ErrorCategory::invalid_argument, "min_cut: voxel_distance holds a negative or non-finite value");
  }
  if (avoid && avoid->size() != n)
    throw Error(ErrorCategory::invalid_argument, "min_cut: avoid needs one flag per voxel (" + std::to_string(n) +
                                                     "), not " + std::to_string(avoid->size()));
  MinCutResult r;
  bool conflict = false;
  for (std::size_t v = 0; v < n; ++v) {
    const std::uint8_t b = raster.bits[v];
    ++r.kinds[static_cast<int>(voxel_kind(b))];
    r.keep_a_voxels += (b & voxel_keep_a) != 0;
    r.keep_b_voxels += (b & voxel_keep_b) != 0;
    if (!conflict && (b & voxel_keep_a) && (b & voxel_keep_b)) conflict = true, r.conflict_voxel = v;
  }
  if (conflict) return r.status = CutStatus::conflict, r;
  if (r.keep_a_voxels == 0) return r.status = CutStatus::no_keep_a, r;
  if (r.keep_b_voxels == 0) return r.status = CutStatus::no_keep_b, r;
  if (!voxel_distance && r.kinds[2] == 0) return r.status = CutStatus::no_overlap, r;

  if (!(cap_cost >= 0) || !std::isfinite(cap_cost))
    throw Error(ErrorCategory::invalid_argument,
                "min_cut: cap_cost must be finite and >= 0 (it is " + std::to_string(cap_cost) + ")");
  const bool caps = cap_cost > 0 && !voxel_distance;
  const KindDistances kd = eq2_distances(n, r.kinds[2]);
  const float table[3] = {static_cast<float>(kd.empty), static_cast<float>(kd.boundary),
                          static_cast<float>(kd.intersection)};
  // With caps charged, beside_weight on a boundary voxel beside the other surface (min_cut.h).
  auto dist_of = [&](std::size_t v) {
    float d = voxel_distance ? (*voxel_distance)[v] : table[static_cast<int>(voxel_kind(raster.bits[v]))];
    if (caps && internal::other_surface_beside(raster, v)) d *= beside_weight;
    return avoid && (*avoid)[v] ? std::max(d, avoid_distance) : d;
  };
  // Runs Boykov-Kolmogorov on g with per-node distances; returns the node colours.
  auto solve = [&](const internal::VoxelFlowGraph& g, const std::vector<float>& dist, double& flow) {
    const std::size_t m = g.voxels();
    internal::VoxelCapacity cap{&g, dist.data()};
    std::vector<float> residual(3 * m, 0.0f);
    internal::VoxelResidual res{&cap, residual.data()};
    std::vector<std::uint8_t> color(m + 2, 0);
    std::vector<std::uint32_t> distance(m + 2, 0), predecessor(m + 2, 0);
    flow = boost::boykov_kolmogorov_max_flow(
        g, cap, res, internal::VoxelReverse{&g},
        boost::make_iterator_property_map(predecessor.begin(), boost::typed_identity_property_map<std::uint32_t>()),
        internal::ByteColorMap{color.data()},
        boost::make_iterator_property_map(distance.begin(), boost::typed_identity_property_map<std::uint32_t>()),
        boost::typed_identity_property_map<std::uint32_t>(), g.source_vertex(), g.sink_vertex());
    return color;
  };
  if (caps) r.outside = outside_flags(raster);
  const std::uint8_t black = static_cast<std::uint8_t>(boost::black_color);
  const VoxelGrid& grid = raster.grid;
  r.labels.assign(n, 0);
  // The cost of the labels on the whole grid, with the weights in force.
  auto cost_of = [&](auto weight) {
    double cost = 0;
    const std::size_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2], sy = nx, sz = nx * ny;
    for (std::size_t z = 0, v = 0; z < nz; ++z)
      for (std::size_t y = 0; y < ny; ++y)
        for (std::size_t x = 0; x < nx; ++x, ++v) {
          const std::uint8_t l = r.labels[v];
          if (x + 1 < nx && l != r.labels[v + 1]) cost += std::min(weight(v), weight(v + 1));
          if (y + 1 < ny && l != r.labels[v + sy]) cost += std::min(weight(v), weight(v + sy));
          if (z + 1 < nz && l != r.labels[v + sz]) cost += std::min(weight(v), weight(v + sz));
        }
    return cost;
  };
  auto t1 = Clock::now(), t2 = t1;
  if (voxel_distance || full_grid) {
    internal::VoxelFlowGraph g(raster);
    std::vector<float> dist(n);
    for (std::size_t v = 0; v < n; ++v) dist[v] = dist_of(v);
    if (caps)
      for (std::size_t v = 0; v < n; ++v)
        if (internal::one_solid_voxel(raster, r.outside, v)) dist[v] = std::max(dist[v], cap_cost);
    t1 = Clock::now();
    const auto color = solve(g, dist, r.flow);
    t2 = Clock::now();
    // The source side is what the source tree reached (black); the rest is the sink's side.
    for (std::size_t v = 0; v < n; ++v) r.labels[v] = color[v] == black ? 0 : 1;
    // Ours: bits (1) + distance (4) + residuals (12) + colour (1) + distance (4) + predecessor
    // (4); Boost's: a timestamp (8, a long) and two bit vectors.
    r.bytes_per_voxel = 1 + 4 + 12 + 1 + 4 + 4 + sizeof(long) + 0.25 + (caps ? 1 : 0) +
                        4.0 * static_cast<double>(r.keep_a_voxels + r.keep_b_voxels) / static_cast<double>(n);
    r.cost = cost_of([&](std::size_t v) { return dist[v]; });
  } else {
    // Eq. 2 with the empty voxels' weight taken to 0: empty voxels then join nothing, so the
    // graph is the voxels that hold a surface (a few percent of the grid). Their cut is a
    // minimum of eq. 2 up to the empty voxels' share (below 6 / (100 k) in all, less than one
    // intersection voxel's weight); empty voxels then take the label of the nearest surface
    // voxel, and so do surface voxels in parts tied to neither terminal.
    constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> id(n, none), node_voxel;
    std::vector<std::uint8_t> node_bits;
    for (std::size_t v = 0; v < n; ++v)
      if ((raster.bits[v] & (voxel_a | voxel_b | voxel_keep_a | voxel_keep_b)) ||
          (caps && internal::one_solid_voxel(raster, r.outside, v))) {
        id[v] = static_cast<std::uint32_t>(node_voxel.size());
        node_voxel.push_back(static_cast<std::uint32_t>(v));
        node_bits.push_back(raster.bits[v]);
      }
    const std::size_t m = node_voxel.size();
    std::vector<std::uint32_t> nbr(6 * m, none);
    std::vector<float> dist(m);
    const std::size_t stride[3] = {1, grid.dims[0], std::size_t(grid.dims[0]) * grid.dims[1]};
    for (std::size_t i = 0; i < m; ++i) {
      const std::size_t v = node_voxel[i];
      const auto c = grid.coords(v);
      for (int axis = 0; axis < 3; ++axis) {
        if (c[axis] > 0) nbr[6 * i + 2 * axis] = id[v - stride[axis]];
        if (c[axis] + 1 < grid.dims[axis]) nbr[6 * i + 2 * axis + 1] = id[v + stride[axis]];
      }
      dist[i] = caps && internal::one_solid_voxel(raster, r.outside, v) ? std::max(cap_cost, dist_of(v)) : dist_of(v);
    }
    std::vector<std::uint32_t> queue;
    internal::VoxelFlowGraph g(node_bits, nbr);
    t1 = Clock::now();
    const auto color = solve(g, dist, r.flow);
    t2 = Clock::now();
    // Parts of the surface graph with no terminal: their label is not the cut's to decide.
    std::vector<std::uint32_t> parent(m);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (std::uint32_t i = 0; i < m; ++i)
      for (int d = 1; d < 6; d += 2)
        if (const std::uint32_t j = nbr[6 * i + d]; j != none) {
          const auto a = find(i), b = find(j);
          if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
    std::vector<char> tied(m, 0);
    for (std::uint32_t i = 0; i < m; ++i)
      if (node_bits[i] & (voxel_keep_a | voxel_keep_b)) tied[find(i)] = 1;
    constexpr std::uint8_t unset = 255;
    r.labels.assign(n, unset);
    std::vector<std::uint8_t> piece_label(m, unset);  // per root of an untied piece
    queue.clear();
    queue.reserve(n);
    for (std::uint32_t i = 0; i < m; ++i)
      if (tied[find(i)]) {
        r.labels[node_voxel[i]] = color[i] == black ? 0 : 1;
        queue.push_back(node_voxel[i]);
      }
    // Breadth-first from the labelled voxels, in index order: deterministic nearest labels.
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::size_t v = queue[head];
      const auto c = grid.coords(v);
      for (int axis = 0; axis < 3; ++axis)
        for (int dir = -1; dir <= 1; dir += 2) {
          if ((dir < 0 && c[axis] == 0) || (dir > 0 && c[axis] + 1 >= grid.dims[axis])) continue;
          const std::size_t q = dir < 0 ? v - stride[axis] : v + stride[axis];
          if (r.labels[q] != unset) continue;
          std::uint8_t l = r.labels[v];
          if (id[q] != none) {  // a surface voxel of an untied piece: the whole piece takes one label
            std::uint8_t& piece = piece_label[find(id[q])];
            if (piece == unset) piece = l;
            l = piece;
          }
          r.labels[q] = l;
          queue.push_back(static_cast<std::uint32_t>(q));
        }
    }
    for (auto& l : r.labels)
      if (l == unset) l = 1;  // cannot happen: the keep voxels are labelled and the grid is connected
    const double surface = static_cast<double>(m) / static_cast<double>(n);
    r.bytes_per_voxel =
        1 + 4 + 1 + 4 /* the BFS queue */ + (caps ? 1 : 0) /* outside */ + surface * (4 + 1 + 24 + 4 + 12 + 1 + 4 + 4 + sizeof(long) + 0.25);
    if (caps)
      r.cost = cost_of([&](std::size_t v) { return id[v] != none ? dist[id[v]] : table[0]; });
    else
      r.cost = cost_of(dist_of);
  }
  r.status = CutStatus::cut;
  r.seconds_build = std::chrono::duration<double>(t1 - t0).count();
  r.seconds_flow = std::chrono::duration<double>(t2 - t1).count();
  return r;
}

}  // namespace graft

#undef GRAFT_HOT_INLINE
