// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/io/atomic_file.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

using namespace graft;
using graft::test::expect_error;
using graft::test::write_text;
namespace fs = std::filesystem;

namespace {

std::vector<std::array<double, 3>> points_of(const SurfaceMesh& m) {
  std::vector<std::array<double, 3>> p;
  for (auto v : m.vertices()) p.push_back({m.point(v).x(), m.point(v).y(), m.point(v).z()});
  return p;
}
std::vector<std::vector<std::uint32_t>> faces_of(const SurfaceMesh& m) {
  std::vector<std::vector<std::uint32_t>> f;
  for (auto fd : m.faces()) {
    std::vector<std::uint32_t> poly;
    for (auto v : vertices_around_face(m.halfedge(fd), m)) poly.push_back(static_cast<std::uint32_t>(v.idx()));
    f.push_back(poly);
  }
  return f;
}

// A binary little-endian PLY with float coordinates, for NaN / infinity / truncation cases.
std::string binary_ply(const std::vector<std::array<float, 3>>& pts, const std::vector<std::array<int, 3>>& tris,
                       std::size_t cut_bytes = 0) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(pts.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(tris.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : pts) s.append(reinterpret_cast<const char*>(p.data()), 12);
  for (const auto& t : tris) {
    s.push_back(3);
    s.append(reinterpret_cast<const char*>(t.data()), 12);
  }
  s.resize(s.size() - cut_bytes);
  return s;
}

const std::vector<std::array<float, 3>> tet_pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<std::array<int, 3>> tet_tris = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};

}  // namespace

TEST(ReadWrite, RoundTripsEveryFormatExactly) {
  SurfaceMesh camel;
  const ReadReport r = read_mesh(test::sample("camel.off"), camel);
  EXPECT_EQ(r.format, "off");
  EXPECT_EQ(r.file_polygons, 19536u);
  EXPECT_EQ(camel.number_of_faces(), 19536u);
  const fs::path dir = test::scratch_dir();
  for (const char* name : {"c.off", "c.obj", "c.ply", "c_ascii.ply", "C.PLY"}) {
    WriteOptions wo;
    wo.binary = std::string(name) != "c_ascii.ply";
    write_mesh(dir / name, camel, wo);
    SurfaceMesh back;
    read_mesh(dir / name, back);
    EXPECT_EQ(points_of(back), points_of(camel)) << name;  // bit-exact coordinates
    EXPECT_EQ(faces_of(back), faces_of(camel)) << name;    // same faces, same order
  }
}

// OFF's per-face colours after a plain "OFF" header, written by hand as other tools write them
// (CGAL reads them only after "COFF"): RGB 0-255, reals 0-1 and an alpha; a file whose faces
// are not all coloured has no colours.
TEST(ReadWrite, OffFaceColoursAreRead) {
  const fs::path dir = test::scratch_dir();
  test::write_text(dir / "coloured.off",
                   "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                   "3 0 2 1 255 0 0\n"
                   "3 0 1 3 0 128 255\n"
                   "3 0 3 2 0 255 0\n"
                   "3 1 2 3 10 20 30\n");
  SurfaceMesh m;
  const ReadReport r = read_mesh(dir / "coloured.off", m);
  ASSERT_EQ(m.number_of_faces(), 4u);
  ASSERT_EQ(r.face_colors.size(), 4u);
  EXPECT_EQ(r.face_colors[0], (Rgb{255, 0, 0}));
  EXPECT_EQ(r.face_colors[1], (Rgb{0, 128, 255}));
  EXPECT_EQ(r.face_colors[2], (Rgb{0, 255, 0}));
  EXPECT_EQ(r.face_colors[3], (Rgb{10, 20, 30}));
  // Reals in [0, 1] (an alpha after them), counts on their own line, comments.
  test::write_text(dir / "reals.off",
                   "OFF\n# a comment\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                   "3 0 2 1 1.0 0.0 0.0 1.0\n"
                   "3 0 1 3 0.0 0.5 1.0 1.0 # blue\n"
                   "3 0 3 2 0 1.0 0 0.5\n"
                   "3 1 2 3 0.2 0.4 0.6 1\n");
  const ReadReport reals = read_mesh(dir / "reals.off", m);
  ASSERT_EQ(reals.face_colors.size(), 4u);
  EXPECT_EQ(reals.face_colors[0], (Rgb{255, 0, 0}));
  EXPECT_EQ(reals.face_colors[1], (Rgb{0, 128, 255}));
  EXPECT_EQ(reals.face_colors[2], (Rgb{0, 255, 0}));
  EXPECT_EQ(reals.face_colors[3], (Rgb{51, 102, 153}));
  // One face without a colour: none.
  test::write_text(dir / "partly.off",
                   "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                   "3 0 2 1\n"
                   "3 0 1 3 0 128 255\n"
                   "3 0 3 2 0 255 0\n"
                   "3 1 2 3 10 20 30\n");
  EXPECT_TRUE(read_mesh(dir / "partly.off", m).face_colors.empty());
  // Without colours (the sample meshes): none.
  EXPECT_TRUE(read_mesh(test::sample("cow.off"), m).face_colors.empty());
}

TEST(ReadWrite, FaceColoursSurviveWritingReadingAndTriangulation) {
  const fs::path dir = test::scratch_dir();
  SurfaceMesh cube = test::to_mesh(test::cube_soup(false));
  WriteOptions wo;
  for (std::size_t i = 0; i < cube.number_of_faces(); ++i)
    wo.face_colors.push_back(Rgb{std::uint8_t(10 * i), std::uint8_t(255 - i), std::uint8_t(i * i)});
  write_mesh(dir / "cube.ply", cube, wo);
  SurfaceMesh back;
  const ReadReport r = read_mesh(dir / "cube.ply", back);
  EXPECT_EQ(r.face_colors, wo.face_colors);

  // A coloured quad cube: each quad's two triangles get the quad's colour.
  SurfaceMesh quads = test::to_mesh(test::cube_soup(true));
  WriteOptions wq;
  for (std::size_t i = 0; i < 6; ++i) wq.face_colors.push_back(Rgb{std::uint8_t(40 * i), 7, 9});
  write_mesh(dir / "quads.ply", quads, wq);
  SurfaceMesh tri;
  const ReadReport rq = read_mesh(dir / "quads.ply", tri);
  EXPECT_EQ(rq.triangulated_polygons, 6u);
  ASSERT_EQ(tri.number_of_faces(), 12u);
  ASSERT_EQ(rq.face_colors.size(), 12u);
  // Each colour is used by exactly two triangles whose normals agree (the same side of the cube).
  std::map<int, std::vector<SurfaceMesh::Face_index>> by_colour;
  std::size_t i = 0;
  for (auto f : tri.faces()) by_colour[rq.face_colors[i++].r].push_back(f);
  ASSERT_EQ(by_colour.size(), 6u);
  for (const auto& [c, fs] : by_colour) {
    ASSERT_EQ(fs.size(), 2u);
    auto normal = [&](SurfaceMesh::Face_index f) {
      auto h = tri.halfedge(f);
      const auto a = tri.point(tri.source(h)), b = tri.point(tri.target(h)), c2 = tri.point(tri.target(tri.next(h)));
      return CGAL::cross_product(b - a, c2 - a);
    };
    const auto n0 = normal(fs[0]), n1 = normal(fs[1]);
    EXPECT_GT(n0 * n1, 0.0) << "colour " << c;
    EXPECT_NEAR(CGAL::cross_product(n0, n1).squared_length(), 0.0, 1e-12);
  }
  const MeshReport rep = inspect_mesh(tri);
  EXPECT_TRUE(rep.closed);
  EXPECT_NEAR(*rep.volume, 1.0, 1e-12);
}

// The OFF variants and layouts the text reader takes: comments anywhere, CRLF lines, the
// counts on the keyword's line or the next, no edge count, COFF/NOFF points with their extras,
// 4OFF homogeneous points, nOFF of dimension 3; each gives the same tetrahedron.
TEST(Read, OffVariantsGiveTheSameMesh) {
  const fs::path dir = test::scratch_dir();
  const std::string faces = "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
  const std::vector<std::pair<std::string, std::string>> files{
      {"plain", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + faces},
      {"comments", "# made by hand\nOFF # keyword\n\n4 4 6 # counts\n0 0 0\n# a comment line\n1 0 0 # x\n0 1 0\n0 0 1\n" +
                       faces + "# the end\n"},
      {"crlf", "OFF\r\n4 4 6\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n0 0 1\r\n3 0 2 1\r\n3 0 1 3\r\n3 1 2 3\r\n3 0 3 2\r\n"},
      {"counts_on_keyword_line", "OFF 4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + faces},
      {"no_edge_count", "OFF\n4 4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + faces},
      {"coff_noff", "CNOFF\n4 4 0\n0 0 0 0 0 1 255 0 0 255\n1 0 0 0 0 1 0 255 0 255\n+0 1 0 0 0 1 0 0 255 255\n0 0 1e0 1 0 0 9 9 9 9\n" +
                        faces},
      {"homogeneous", "4OFF\n4 4 6\n0 0 0 2\n2 0 0 2\n0 0.5 0 0.5\n0 0 -1 -1\n" + faces},
      {"dimension", "nOFF\n3\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + faces},
  };
  SurfaceMesh reference;
  read_mesh_from_memory(files[0].second, "off", reference);
  ASSERT_EQ(reference.number_of_faces(), 4u);
  for (const auto& [what, text] : files) {
    SurfaceMesh m;
    read_mesh_from_memory(text, "off", m, {}, what);
    EXPECT_EQ(points_of(m), points_of(reference)) << what;
    EXPECT_EQ(faces_of(m), faces_of(reference)) << what;
  }
  // Faults, each named with its line.
  const std::vector<std::pair<std::string, std::vector<std::string>>> bad{
      {"OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n# " + std::string(60, '-') + "\n",
       {"the header announces 4 points, the file ends after 3"}},
      {"OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1\n", {"line 7", "a face announces 3 corners and lists fewer"}},
      {"OFF\n4 1 0\n0 0 0\n1 x 0\n0 1 0\n0 0 1\n3 0 1 2\n", {"line 4", "'x' is not a number"}},
      {"OFF\n4 1 0\n0 0 0\n1 0\n0 1 0\n0 0 1\n3 0 1 2\n", {"line 4", "a point needs three coordinates"}},
      {"OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 -1 2\n", {"line 7", "a face's corner '-1' is not a point's number"}},
      {"OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nthree 0 1 2\n", {"line 7", "a face starts with its number of corners"}},
      {"OFF\nfour 1 0\n", {"line 2", "counts of points and faces must be whole numbers"}},
      {"OFF\n4\n", {"line 2", "expected the counts"}},
      {"OFF\n-4 1 0\n", {"a count cannot be negative"}},
      {"3OFF\n", {"unknown keyword '3OFF'"}},
      {"nOFF 4\n", {"dimension '4': only 3 is read"}},
      {"4OFF\n3 1 0\n0 0 0 1\n1 0 0 0\n0 1 0 1\n3 0 1 2\n", {"line 4", "a point at infinity"}},
      {"0 0 0\n", {"does not start with an OFF keyword"}},
      {"# nothing\n", {"nothing but comments"}},
  };
  for (const auto& [text, words] : bad) {
    SurfaceMesh m;
    std::vector<std::string> all = words;
    all.push_back("the test");
    expect_error([&] { read_mesh_from_memory(text, "off", m, {}, "the test"); },
                 text.find("infinity") != std::string::npos || text.find("4OFF") == 0 ? ErrorCategory::invalid_mesh
                                                                                         : ErrorCategory::io,
                 all);
  }
}

// A polygon whose outline crosses itself, or has no area, is refused before CGAL's
// triangulation (which crashed on it: a twisted pentagon found by fuzz_read_obj); a PLY
// property before any element is refused before CGAL's reader (which indexed an empty list).
TEST(Read, PolygonsThatCannotBeSplitAndBrokenPlyHeadersAreRefused) {
  SurfaceMesh m;
  expect_error([&] {
    read_mesh_from_memory("v 1 -1 1\nv -1 -1 -1\nv 1 1 1\nv 1 1 -1\nv -1 -1 1\nf 1 2 3 4 5\n", "obj", m);
  }, ErrorCategory::invalid_mesh, {"a polygon of 5 corners cannot be split into triangles", "crosses itself"});
  expect_error([&] {
    read_mesh_from_memory("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nv 4 0 0\nf 1 2 3 4 5\n", "obj", m);
  }, ErrorCategory::invalid_mesh, {"cannot be split", "normal is zero"});
  // A flat, simple pentagon is split.
  const ReadReport r = read_mesh_from_memory("v 0 0 0\nv 2 0 0\nv 2 2 0\nv 1 3 0\nv 0 2 0\nf 1 2 3 4 5\n", "obj", m);
  EXPECT_EQ(m.number_of_faces(), 3u);
  EXPECT_EQ(r.triangulated_polygons, 1u);
  expect_error([&] {
    read_mesh_from_memory("ply\nformat ascii 1.0\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n", "ply", m);
  }, ErrorCategory::io, {"property before any element"});
  // A negative element count (CGAL's reader read on for ever: fuzz_read_ply's timeout).
  expect_error([&] {
    read_mesh_from_memory("ply\nformat ascii 1.0\nelement vertex -1\nproperty float x\nend_header\n0 0 0\n", "ply", m);
  }, ErrorCategory::io, {"the element 'vertex' the count '-1', not a whole number from 0"});
  // A header without end_header (CGAL's reader sized 99999999 records: fuzz_read_ply's out of memory).
  expect_error([&] {
    read_mesh_from_memory("ply\nformat ascii 1.0\nelement vertex 99999999\n0 0 0\n1 0 0\n", "ply", m);
  }, ErrorCategory::io, {"no end_header line"});
  // Integer coordinates and a second vertex element (CGAL's reader read through a null pointer).
  expect_error([&] {
    read_mesh_from_memory("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty uint y\nproperty float z\n"
                          "end_header\n0 0 0\n", "ply", m);
  }, ErrorCategory::io, {"vertex coordinate 'y' is of type 'uint'"});
  expect_error([&] {
    read_mesh_from_memory("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nelement vertex 1\nend_header\n0\n0\n",
                          "ply", m);
  }, ErrorCategory::io, {"two elements named 'vertex'"});
}

TEST(Read, StlAsciiAndBinaryGiveTheSameClosedCube) {
  const fs::path dir = test::scratch_dir();
  const auto soup = test::cube_soup(false);
  std::string ascii = "solid cube\n";
  std::string binary(80, ' ');
  const std::uint32_t n = static_cast<std::uint32_t>(soup.faces.size());
  binary.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& f : soup.faces) {
    ascii += " facet normal 0 0 0\n  outer loop\n";
    const float zero[3] = {0, 0, 0};
    binary.append(reinterpret_cast<const char*>(zero), 12);
    for (auto v : f) {
      const auto& p = soup.points[v];
      ascii += "   vertex " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
      const float q[3] = {float(p[0]), float(p[1]), float(p[2])};
      binary.append(reinterpret_cast<const char*>(q), 12);
    }
    binary.append(2, '\0');
    ascii += "  endloop\n endfacet\n";
  }
  ascii += "endsolid cube\n";
  write_text(dir / "a.stl", ascii);
  write_text(dir / "b.stl", binary);
  for (const char* name : {"a.stl", "b.stl"}) {
    SurfaceMesh m;
    read_mesh(dir / name, m);
    const MeshReport r = inspect_mesh(m);
    EXPECT_EQ(r.vertices, 8u) << name;
    EXPECT_EQ(r.faces, 12u) << name;
    EXPECT_TRUE(r.closed) << name;
    EXPECT_NEAR(*r.volume, 1.0, 1e-6) << name;
  }
}

TEST(Read, RepairsSoupsIntoOrientedManifoldMeshes) {
  const fs::path dir = test::scratch_dir();
  // Every triangle with its own three points, one of them flipped: merged and re-oriented.
  auto soup = test::cube_soup(false);
  test::Soup loose;
  for (std::size_t f = 0; f < soup.faces.size(); ++f) {
    std::vector<std::size_t> poly;
    for (auto v : soup.faces[f]) {
      poly.push_back(loose.points.size());
      loose.points.push_back(soup.points[v]);
    }
    if (f == 3) std::swap(poly[1], poly[2]);
    loose.faces.push_back(poly);
  }
  loose.faces.push_back({0, 0, 1});            // degenerate: removed
  loose.faces.push_back(loose.faces.front());  // repeated: removed
  write_text(dir / "loose.off", test::to_off(loose));
  SurfaceMesh m;
  const ReadReport r = read_mesh(dir / "loose.off", m);
  EXPECT_EQ(r.merged_points, 36u - 8u);
  EXPECT_EQ(r.removed_polygons, 2u);
  EXPECT_EQ(r.reversed_polygons, 1u);
  const MeshReport rep = inspect_mesh(m);
  EXPECT_TRUE(rep.closed);
  EXPECT_EQ(rep.vertices, 8u);
  EXPECT_NEAR(*rep.volume, 1.0, 1e-12);

  // A cube turned inside out is read outward.
  auto inside_out = test::cube_soup(false);
  for (auto& f : inside_out.faces) std::reverse(f.begin(), f.end());
  write_text(dir / "inverted.off", test::to_off(inside_out));
  const ReadReport ri = read_mesh(dir / "inverted.off", m);
  EXPECT_EQ(ri.reversed_polygons, 12u);
  EXPECT_NEAR(*inspect_mesh(m).volume, 1.0, 1e-12);

  // Two tetrahedra touching at one corner: the corner is split, the result is manifold.
  test::Soup pinched;
  pinched.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  pinched.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}, {0, 4, 5}, {0, 6, 4}, {4, 6, 5}, {0, 5, 6}};
  write_text(dir / "pinched.off", test::to_off(pinched));
  const ReadReport rp = read_mesh(dir / "pinched.off", m);
  EXPECT_EQ(rp.split_points, 1u);
  const MeshReport pr = inspect_mesh(m);
  EXPECT_TRUE(pr.manifold());
  EXPECT_TRUE(pr.closed);
  EXPECT_EQ(pr.components, 2u);
  EXPECT_GT(*pr.volume, 0.0);

  // Two closed tetrahedra touching along an edge, each with its own copies of the edge's two
  // points (as a clean file has them): the file joins each surface already, so the copies are
  // not merged (merged, the edge would have four faces, and orienting would open the surface).
  test::Soup touching;
  touching.points = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0.5}, {0, 1, 0.5},
                     {0, 0, 0}, {0, 0, 1}, {-1, 0, 0.5}, {0, -1, 0.5}};
  touching.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {4, 5, 6}, {4, 7, 5}, {4, 6, 7}, {5, 7, 6}};
  write_text(dir / "touching.off", test::to_off(touching));
  const ReadReport rt = read_mesh(dir / "touching.off", m);
  EXPECT_EQ(rt.merged_points, 0u);
  EXPECT_EQ(rt.split_points, 0u);
  const MeshReport tr = inspect_mesh(m);
  EXPECT_TRUE(tr.manifold());
  EXPECT_TRUE(tr.closed) << tr.border_edges << " border edges";
  EXPECT_EQ(tr.components, 2u);
  EXPECT_EQ(tr.vertices, 8u);
  EXPECT_GT(*tr.volume, 0.0);

  // With repairs off, a file that is not a clean mesh is an error, not silently changed.
  ReadOptions strict;
  strict.repair = false;
  strict.orient = false;
  expect_error([&] { read_mesh(dir / "loose.off", m, strict); }, ErrorCategory::invalid_mesh,
               {"loose.off", "do not form"});
}

TEST(Read, BadFilesGetErrorsNamingTheFileAndTheProblem) {
  const fs::path dir = test::scratch_dir();
  SurfaceMesh m = test::to_mesh(test::cube_soup());
  auto bad = [&](const fs::path& p, ErrorCategory c, std::initializer_list<std::string> parts) {
    std::vector<std::string> all(parts);
    all.push_back(p.filename().string());
    try {
      read_mesh(p, m);
      ADD_FAILURE() << p << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(to_string(e.category())), to_string(c)) << p << ": " << e.what();
      for (const auto& s : all)
        EXPECT_NE(std::string(e.what()).find(s), std::string::npos) << s << " not in " << e.what();
    }
    EXPECT_EQ(m.number_of_faces(), 0u) << "the output mesh is left empty";
  };
  bad(dir / "missing.off", ErrorCategory::io, {"no such file"});
  fs::create_directories(dir / "folder.off");
  bad(dir / "folder.off", ErrorCategory::io, {"folder"});
  write_text(dir / "empty.off", "");
  bad(dir / "empty.off", ErrorCategory::io, {"empty"});
  write_text(dir / "mesh.xyz", "1 2 3\n");
  bad(dir / "mesh.xyz", ErrorCategory::io, {"unknown mesh format", ".off"});

  // Truncated text and binary files.
  const std::string camel = test::read_text(test::sample("camel.off"));
  write_text(dir / "truncated.off", camel.substr(0, camel.size() / 2));
  bad(dir / "truncated.off", ErrorCategory::io, {"cannot parse"});
  write_text(dir / "truncated.ply", binary_ply(tet_pts, tet_tris, 7));
  bad(dir / "truncated.ply", ErrorCategory::io, {"face element's list of 3 values runs past the end of the file"});
  // A list count the file cannot hold is refused before CGAL allocates for it (2^31 - 1 ints:
  // 30 s and 8.4 GB until 2026-12-25).
  std::string bomb = binary_ply(tet_pts, tet_tris);
  const std::size_t first_face = bomb.find("end_header\n") + 11 + 12 * tet_pts.size();
  bomb[first_face] = static_cast<char>(255);  // a uchar count: 255 corners, more than are left
  write_text(dir / "list_bomb.ply", bomb);
  bad(dir / "list_bomb.ply", ErrorCategory::io, {"list of 255 values runs past the end"});
  std::string stl(80, ' ');
  const std::uint32_t n = 10;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  stl.append(5 * 50, '\0');
  write_text(dir / "truncated.stl", stl);
  bad(dir / "truncated.stl", ErrorCategory::io, {"not a valid STL"});

  // Binary garbage under every extension.
  std::mt19937 rng(7);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(rng() & 0xff);
  for (const char* ext : {"off", "obj", "ply", "stl"}) {
    write_text(dir / ("garbage." + std::string(ext)), garbage);
    bad(dir / ("garbage." + std::string(ext)), ErrorCategory::io, {"garbage"});
  }
  // A text file with no mesh in it.
  write_text(dir / "words.obj", "# just a comment\nhello world\n");
  try {
    read_mesh(dir / "words.obj", m);
    ADD_FAILURE() << "words.obj read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("words.obj"), std::string::npos) << e.what();
  }

  // Non-finite coordinates.
  auto nan_pts = tet_pts;
  nan_pts[2][1] = std::numeric_limits<float>::quiet_NaN();
  write_text(dir / "nan.ply", binary_ply(nan_pts, tet_tris));
  bad(dir / "nan.ply", ErrorCategory::invalid_mesh, {"NaN or infinite", "point 2"});
  auto inf_pts = tet_pts;
  inf_pts[3][0] = std::numeric_limits<float>::infinity();
  write_text(dir / "inf.ply", binary_ply(inf_pts, tet_tris));
  bad(dir / "inf.ply", ErrorCategory::invalid_mesh, {"NaN or infinite", "point 3"});
  write_text(dir / "nan.off", "OFF\n3 1 0\n0 0 0\nnan 1 0\n0 1 0\n3 0 1 2\n");
  try {
    read_mesh(dir / "nan.off", m);
    ADD_FAILURE() << "nan.off read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nan.off"), std::string::npos);
  }

  // No faces; an index out of range.
  write_text(dir / "points.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  bad(dir / "points.off", ErrorCategory::invalid_mesh, {"no faces"});
  write_text(dir / "index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  try {
    read_mesh(dir / "index.off", m);
    ADD_FAILURE() << "index.off read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("index.off"), std::string::npos) << e.what();
  }
  write_text(dir / "degenerate.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1\n");
  bad(dir / "degenerate.off", ErrorCategory::invalid_mesh, {"no face is left"});
}

TEST(Write, IsAtomicAndNeverOverwritesInputs) {
  const fs::path dir = test::scratch_dir();
  const SurfaceMesh cube = test::to_mesh(test::cube_soup());
  const fs::path input = dir / "in.off";
  write_mesh(input, cube);
  const std::string original = test::read_text(input);

  WriteOptions wo;
  wo.inputs = {input};
  expect_error([&] { write_mesh(input, cube, wo); }, ErrorCategory::io, {"refusing to write over the input"});
  fs::create_directories(dir / "sub");
  expect_error([&] { write_mesh(dir / "sub" / ".." / "in.off", cube, wo); }, ErrorCategory::io, {"refusing"});
  fs::create_hard_link(input, dir / "link.off");
  expect_error([&] { write_mesh(dir / "link.off", cube, wo); }, ErrorCategory::io, {"refusing"});
  EXPECT_EQ(test::read_text(input), original);

  expect_error([&] { write_mesh(dir / "out.stl", cube); }, ErrorCategory::io, {"cannot write the format"});
  expect_error([&] { write_mesh(dir / "nofolder" / "out.off", cube); }, ErrorCategory::io, {"does not exist"});
  WriteOptions wrong;
  wrong.face_colors = {Rgb{1, 2, 3}};
  expect_error([&] { write_mesh(input, cube, wrong); }, ErrorCategory::invalid_argument,
               {"1 face colours given for 12 faces"});
  EXPECT_EQ(test::read_text(input), original);

  // A writer that fails half-way leaves the old file and no temporary file behind.
  const fs::path target = dir / "target.txt";
  write_text(target, "old contents");
  EXPECT_THROW(io::write_file_atomically(target,
                                         [](std::ostream& os) {
                                           os << "half";
                                           throw Error(ErrorCategory::internal, "simulated failure");
                                         }),
               Error);
  EXPECT_EQ(test::read_text(target), "old contents");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 4u);  // in.off, link.off, sub, target.txt and nothing else
  EXPECT_TRUE(fs::exists(dir / "sub"));
  io::write_file_atomically(target, [](std::ostream& os) { os << "new"; });
  EXPECT_EQ(test::read_text(target), "new");
}

namespace {
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}
}  // namespace

// A batch renames its outputs only on commit; destroyed without one it leaves nothing and no
// existing file changed; a path staged twice keeps the later content; staged() finds the temporary.
TEST(Write, ABatchCommitsItsOutputsTogetherOrNotAtAll) {
  const fs::path dir = test::scratch_dir();
  write_text(dir / "kept.txt", "old");
  {
    io::OutputBatch batch;
    io::write_file_atomically(dir / "kept.txt", [](std::ostream& os) { os << "new"; });
    io::write_file_atomically(dir / "other.txt", [](std::ostream& os) { os << "other"; });
    EXPECT_EQ(batch.size(), 2u);
    EXPECT_EQ(test::read_text(dir / "kept.txt"), "old");
    EXPECT_FALSE(fs::exists(dir / "other.txt"));
    ASSERT_TRUE(batch.staged(dir / "other.txt"));
    EXPECT_EQ(test::read_text(*batch.staged(dir / "other.txt")), "other");
    EXPECT_FALSE(batch.staged(dir / "none.txt"));
  }  // no commit: a command that failed
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"kept.txt"});
  EXPECT_EQ(test::read_text(dir / "kept.txt"), "old");

  {
    io::OutputBatch batch;
    io::write_file_atomically(dir / "a.txt", [](std::ostream& os) { os << "first"; });
    io::write_file_atomically(dir / "b.txt", [](std::ostream& os) { os << "b"; });
    io::write_file_atomically(dir / "." / "a.txt", [](std::ostream& os) { os << "second"; });
    EXPECT_EQ(batch.size(), 2u);
    {
      io::OutputBatch inner;  // the innermost batch takes the writes; the outer one is back after it
      io::write_file_atomically(dir / "c.txt", [](std::ostream& os) { os << "c"; });
      EXPECT_EQ(io::OutputBatch::current(), &inner);
    }
    EXPECT_EQ(io::OutputBatch::current(), &batch);
    batch.commit();
    EXPECT_EQ(batch.size(), 0u);
  }
  EXPECT_EQ(io::OutputBatch::current(), nullptr);
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"a.txt", "b.txt", "kept.txt"}));
  EXPECT_EQ(test::read_text(dir / "a.txt"), "second");
}

// SIGINT, SIGTERM and SIGHUP with the handlers installed: the process ends by the signal as it
// would have, and neither a staged output nor the temporary of a write in progress is left.
TEST(WriteDeathTest, ASignalRemovesTheTemporaries) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    const fs::path dir = test::scratch_dir() / ("signal" + std::to_string(sig));
    fs::create_directories(dir);
    write_text(dir / "kept.txt", "old");
    EXPECT_EXIT(
        {
          std::signal(sig, SIG_DFL);  // (a test run under nohup starts with SIGHUP ignored)
          io::remove_temporaries_on_signals();
          io::OutputBatch batch;
          io::write_file_atomically(dir / "staged.txt", [](std::ostream& os) { os << "staged"; });
          io::write_file_atomically(dir / "kept.txt", [&](std::ostream& os) {
            os << std::string(1 << 20, 'x') << std::flush;
            std::raise(sig);  // in the middle of a write
          });
          std::exit(0);
        },
        testing::KilledBySignal(sig), "");
    EXPECT_EQ(names_in(dir), std::vector<std::string>{"kept.txt"}) << "signal " << sig;
    EXPECT_EQ(test::read_text(dir / "kept.txt"), "old");
  }
}

// The stream and memory readers give the mesh the file reader gives, and name their source.
TEST(Read, FromAStreamOrMemoryAsFromTheFile) {
  const fs::path dir = test::scratch_dir();
  const SurfaceMesh cube = test::to_mesh(test::cube_soup());
  for (const std::string ext : {"off", "obj", "ply"}) {
    const fs::path p = dir / ("cube." + ext);
    write_mesh(p, cube);
    SurfaceMesh from_file, from_stream, from_memory;
    read_mesh(p, from_file);
    std::ifstream in(p, std::ios::binary);
    std::string format = "." + ext;  // as an extension, in capitals: the same format
    std::transform(format.begin(), format.end(), format.begin(), [](char c) { return static_cast<char>(std::toupper(c)); });
    read_mesh(in, format, from_stream);
    const std::string bytes = test::read_text(p);
    read_mesh_from_memory(bytes, ext, from_memory);
    EXPECT_EQ(points_of(from_stream), points_of(from_file)) << ext;
    EXPECT_EQ(faces_of(from_stream), faces_of(from_file)) << ext;
    EXPECT_EQ(points_of(from_memory), points_of(from_file)) << ext;
    EXPECT_EQ(faces_of(from_memory), faces_of(from_file)) << ext;
  }
  SurfaceMesh m;
  expect_error([&] { read_mesh_from_memory("OFF\n3 1 0\n0 0 0\n1 0 0\n", "off", m, {}, "the upload"); },
               ErrorCategory::io, {"the upload"});
  expect_error([&] { read_mesh_from_memory("", "off", m); }, ErrorCategory::io, {"the input", "empty"});
  expect_error([&] { read_mesh_from_memory("OFF\n", "xyz", m); }, ErrorCategory::io, {"unknown mesh format"});
}
