// SPDX-License-Identifier: GPL-3.0-or-later
// graft_quality: the quality scoreboard (issue 15). A seeded corpus of cases made from CGAL's
// sample meshes, each run through the `graft` command as a user would run it, and judged from
// the files it wrote by checks of this harness's own (CGAL PMP and plain counting), never by
// the pipeline's counters.
//
// The pieces: corpus.cpp makes the cases (inputs written into the case's folder, the command
// to run, the expectations), measure.cpp reads a written mesh as a polygon soup and measures
// it, main.cpp runs the cases and writes the report.
#pragma once

#include <graft/core/types.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace graft::quality {

namespace fs = std::filesystem;
using Vec3 = std::array<double, 3>;
using Box = std::array<double, 6>;  // x0 y0 z0 x1 y1 z1

// ---------------------------------------------------------------------------------------------
// Deterministic randomness: splitmix64 (the same numbers on every platform and library, which
// std::uniform_real_distribution does not promise).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  Vec3 unit_vector();  // uniform on the sphere
 private:
  std::uint64_t s_;
};
std::uint64_t seed_of(const std::string& text);  // FNV-1a of a case name

// ---------------------------------------------------------------------------------------------
// A mesh file read as it is: no merging, no repair, no orientation (measure.cpp).
struct Soup {
  std::vector<Vec3> points;
  std::vector<std::vector<std::size_t>> faces;
};
Soup read_soup(const fs::path& path);  // throws std::runtime_error when unreadable
Soup soup_of(const SurfaceMesh& mesh);

// What the harness measures on a written mesh.
struct Shape {
  bool read = false;          // the file exists and parses
  std::size_t faces = 0;
  bool triangles = false;     // every face a triangle
  std::size_t border_edges = 0, nonmanifold_edges = 0;
  bool manifold = false;      // an oriented 2-manifold (with or without border): CGAL's soup test
  bool closed = false;        // manifold, no border edge
  std::size_t pieces = 0;     // connected components (faces sharing vertices)
  std::size_t border_loops = 0;
  double border_length = 0;
  std::vector<Vec3> border_points;  // the border vertices
  std::vector<std::pair<Vec3, Vec3>> border_segments;  // the border edges
  Box box{};
  double diagonal = 0;
  // Self-intersecting face pairs (PMP::self_intersections on the soup made a mesh; pinched
  // vertices are split for it).
  std::vector<std::pair<std::size_t, std::size_t>> crossing_pairs;
  bool crossings_known = false;
};
Shape measure(const Soup& soup, bool self_intersections = true);

// The crossing pairs of `out` that are not pairs of an input: a pair is an input's own when
// both faces are congruent (same edge lengths) to the faces of a self-intersecting pair of
// one input, at the same distance from each other (inputs and the output may be moved
// rigidly). `inputs` are the inputs' soups with their measured shapes.
std::size_t new_crossings(const Soup& out, const Shape& out_shape,
                          const std::vector<std::pair<const Soup*, const Shape*>>& inputs, double diagonal);
std::vector<std::size_t> crossing_faces(const Shape& shape);
// The border of `part` that is not border of `input` (matched by exact coordinates): its loops
// (connected components), its length and its points.
struct NewBorder {
  std::size_t loops = 0;
  double length = 0;
  std::vector<Vec3> points;
};
NewBorder new_border(const Shape& part, const Shape& input);

// Distances from points to a triangle soup (an AABB tree).
class Distance {
 public:
  explicit Distance(const Soup& soup);
  ~Distance();
  Distance(const Distance&) = delete;
  Distance& operator=(const Distance&) = delete;
  double operator()(const Vec3& p) const;
  bool empty() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
// The samples of a soup a distance is measured at: every used vertex and every face centroid.
std::vector<Vec3> samples(const Soup& soup);
bool inside(const Box& b, const Vec3& p);
// max over samples of `from` (inside `box` when given) of their distance to `to`; 0 without samples.
double one_sided(const std::vector<Vec3>& from, const Distance& to, const Box* box = nullptr);

// ---------------------------------------------------------------------------------------------
// A corpus mesh, loaded once.
struct Model {
  std::string name;
  fs::path file;
  bool closed = false;  // as the issue lists it (checked on load)
  SurfaceMesh mesh;
  Box box{};
  double diagonal = 0;
  // Made on first use:
  std::shared_ptr<Soup> soup;
  std::shared_ptr<Shape> shape;           // with its own crossings
  std::shared_ptr<SurfaceMesh> remeshed;  // re-meshed, perturbed copy (the database's and align's)
  std::map<int, std::shared_ptr<SurfaceMesh>> subdivided;  // Loop subdivisions by level
};

// How one case came out. Every field is measured from the written files (and the command's
// exit code and JSON, which are reported beside, never trusted).
struct Outcome {
  int exit_code = -1;
  std::string status;  // the command's own word (its JSON "status"), for the report
  bool success = false;
  bool lied = false;   // the command said success (exit 0) and the measure says otherwise
  std::string failure; // why the measure failed, short
  double seconds = 0;  // the command's wall time
  std::map<std::string, double> figures;  // named figures for report.json (sorted names)
  // For the picture of a failing case: what went in, what came out, which output faces to mark.
  std::vector<fs::path> inputs, outputs;
  std::vector<Vec3> markers;  // points to show (a reference loop, a stroke)
};

struct Case {
  std::string family, name;  // name is unique within the family
  const Model* model = nullptr;
  fs::path dir;              // the case's folder (made by prepare)
  std::function<void()> prepare;                     // writes the inputs
  std::function<std::vector<std::string>()> command; // graft's arguments (after the program)
  std::function<void(Outcome&)> judge;               // reads the outputs, fills the outcome
};

struct Corpus {
  fs::path data;   // CGAL's meshes
  fs::path work;   // out/quality/cases
  std::vector<std::unique_ptr<Model>> models;
  const Model& model(const std::string& name) const;
};

// The families, in report order.
const std::vector<std::string>& family_names();
// Loads the corpus meshes (the fixed list of the issue).
Corpus load_corpus(const fs::path& data, const fs::path& work);
// Every case of `family`, in a fixed order.
std::vector<Case> make_cases(Corpus& corpus, const std::string& family);

// Shared geometry helpers (corpus.cpp).
Box box_of(const std::vector<Vec3>& points);
double diagonal_of(const Box& b);
std::string box_arg(const Box& b);
void write_text(const fs::path& path, const std::string& text);
std::string read_text(const fs::path& path);

}  // namespace graft::quality
