// SPDX-License-Identifier: GPL-3.0-or-later
// The foundation subcommands of `graft`: info, render, select, transform.
#include "cli.h"

#include <graft/composition/compose.h>
#include <graft/core/selection.h>
#include <graft/registration/align.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/atomic_file.h>
#include <graft/io/write_mesh.h>
#include <graft/render/render.h>
#include <graft/render/render_mesh.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <cstdio>
#include <iostream>
#include <sstream>

#include <unistd.h>

namespace graft::cli {

ProgressCallback terminal_progress() {
  if (!::isatty(STDERR_FILENO)) return {};
  return [](std::string_view stage, double fraction) {
    const int width = 30, done = static_cast<int>(fraction * width + 0.5);
    std::fprintf(stderr, "\r%-14.*s [%.*s%*s] %3d%%", static_cast<int>(stage.size()), stage.data(), done,
                 "##############################", width - done, "", static_cast<int>(fraction * 100 + 0.5));
    if (fraction >= 1.0) std::fprintf(stderr, "\n");
    std::fflush(stderr);
    return true;
  };
}

namespace {
CLI::Validator number_at_least(bool strict) {
  return CLI::Validator(
      [strict](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool number = end && end != text.c_str() && *end == '\0' && std::isfinite(v);
        if (number && (strict ? v > 0 : v >= 0)) return {};
        return "'" + text + "' is not a number " + (strict ? "greater than 0" : "of at least 0");
      },
      strict ? "POSITIVE" : "NON-NEGATIVE");
}
}  // namespace

CLI::Validator positive() { return number_at_least(true); }
CLI::Validator non_negative() { return number_at_least(false); }

void write_json(const std::string& path, const Json& j, const std::vector<std::filesystem::path>& inputs) {
  io::write_file_atomically(
      path, [&](std::ostream& os) { os << j.dump(2) << '\n'; }, inputs);
}

Json report_json(const MeshReport& r) {
  Json j;
  j["vertices"] = r.vertices;
  j["isolated_vertices"] = r.isolated_vertices;
  j["edges"] = r.edges;
  j["faces"] = r.faces;
  j["triangle_mesh"] = r.triangle_mesh;
  j["closed"] = r.closed;
  j["border_edges"] = r.border_edges;
  j["border_loops"] = r.border_loops;
  j["components"] = r.components;
  j["manifold"] = r.manifold();
  j["non_manifold_vertices"] = r.non_manifold_vertices;
  j["degenerate_faces"] = r.degenerate_faces;
  j["euler_characteristic"] = r.euler_characteristic;
  if (r.genus) j["genus"] = *r.genus;
  j["bbox_min"] = r.bbox_min;
  j["bbox_max"] = r.bbox_max;
  j["bbox_diagonal"] = r.bbox_diagonal;
  j["area"] = r.area;
  if (r.volume) j["volume"] = *r.volume;
  if (r.self_intersections) j["self_intersections"] = *r.self_intersections;
  return j;
}

Json read_report_json(const ReadReport& r) {
  Json j;
  j["format"] = r.format;
  j["file_points"] = r.file_points;
  j["file_polygons"] = r.file_polygons;
  j["merged_points"] = r.merged_points;
  j["removed_polygons"] = r.removed_polygons;
  j["removed_points"] = r.removed_points;
  j["split_points"] = r.split_points;
  j["reversed_polygons"] = r.reversed_polygons;
  j["triangulated_polygons"] = r.triangulated_polygons;
  j["face_colors"] = !r.face_colors.empty();
  return j;
}

void print_fields(const Json& j) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::cout << it.key() << ":";
    if (it->is_array()) {
      for (const auto& v : *it) std::cout << ' ' << v.dump();
    } else if (it->is_string()) {
      std::cout << ' ' << it->get<std::string>();
    } else if (it->is_number_float()) {
      std::ostringstream os;
      os.precision(10);
      os << it->get<double>();
      std::cout << ' ' << os.str();
    } else {
      std::cout << ' ' << it->dump();
    }
    std::cout << '\n';
  }
}

void add_json_option(CLI::App* cmd, std::string& path) {
  cmd->add_option("--json", path, "also write the figures to this JSON file");
}

void exit_statuses(CLI::App* cmd, const std::vector<std::pair<int, std::string>>& statuses, const std::string& before) {
  std::string text = before;
  if (!text.empty()) text += "\n\n";
  text += "Exit status:";
  for (const auto& [code, meaning] : statuses) text += "\n  " + std::to_string(code) + "  " + meaning;
  cmd->footer(text);
}

void write_both(const std::string& path_1, const SurfaceMesh& mesh_1, const std::string& path_2,
                const SurfaceMesh& mesh_2, const WriteOptions& options) {
  write_mesh(path_1, mesh_1, options);
  try {
    write_mesh(path_2, mesh_2, options);
  } catch (...) {  // both or neither
    std::error_code ec;
    std::filesystem::remove(path_1, ec);
    throw;
  }
}

void check_outputs(const std::vector<std::string>& outputs, const std::vector<std::filesystem::path>& inputs) {
  io::check_outputs_writable(std::vector<std::filesystem::path>(outputs.begin(), outputs.end()), inputs);
}

LoadedMesh load(const std::string& path) {
  LoadedMesh m;
  m.path = path;
  m.read = read_mesh(m.path, m.mesh);
  return m;
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A palette for meshes drawn together without colours of their own.
const Rgb palette[] = {{200, 200, 205}, {230, 150, 90}, {110, 160, 220}, {140, 200, 120}, {210, 120, 170}};

}  // namespace

void add_info(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("info",
                                 "Print what a mesh file holds: counts, closed, border loops, components, "
                                 "manifoldness, degenerate faces, optionally self-intersections");
  exit_statuses(cmd, {{0, "the report was printed"}, {1, bad_input}});
  struct Args {
    std::string mesh, json;
    bool self_intersections = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("MESH", a->mesh, "mesh file (.off .obj .ply .stl)")->required();
  cmd->add_flag("--self-intersections", a->self_intersections, "also count pairs of intersecting faces (slower)");
  add_json_option(cmd, a->json);
  cmd->callback([a, &status] {
    const auto t0 = std::chrono::steady_clock::now();
    check_outputs({a->json}, {a->mesh});
    LoadedMesh m = load(a->mesh);
    InspectOptions opt;
    opt.self_intersections = a->self_intersections;
    const MeshReport r = inspect_mesh(m.mesh, opt);
    Json j;
    j["file"] = a->mesh;
    const Json read = read_report_json(m.read), figures = report_json(r);
    for (const auto& [k, v] : read.items()) j[k] = v;
    for (const auto& [k, v] : figures.items()) j[k] = v;
    j["seconds"] = seconds_since(t0);
    print_fields(j);
    if (!a->json.empty()) write_json(a->json, j, {m.path});
    status = 0;
  });
}

void add_render(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("render", "Draw one or more meshes, shaded, into a PNG picture (headless)");
  exit_statuses(cmd, {{0, "the picture was written"}, {1, bad_input}});
  struct Args {
    std::vector<std::string> meshes;
    std::string out, view = "iso", json;
    int size = 800;
    bool edges = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("MESH", a->meshes, "mesh files, drawn together in one picture")->required();
  cmd->add_option("-o,--output", a->out, "the PNG file to write")->required();
  cmd->add_option("--view", a->view, "front | side | top | iso")->capture_default_str();
  cmd->add_option("--size", a->size, "width and height in pixels (16..8192)")->capture_default_str();
  cmd->add_flag("--edges", a->edges, "draw the triangle edges too");
  add_json_option(cmd, a->json);
  cmd->callback([a, &status] {
    const auto t0 = std::chrono::steady_clock::now();
    {
      std::string ext = std::filesystem::path(a->out).extension().string();
      for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (ext != ".png")
        throw Error(ErrorCategory::invalid_argument,
                    "render: '" + a->out + "' does not end in .png; graft renders PNG pictures only",
                    "name the output OUT.png");
    }
    render::RenderOptions opt;
    opt.view = render::parse_view(a->view);
    opt.size = a->size;
    opt.edges = a->edges;
    std::vector<render::RenderMesh> drawn;
    std::vector<std::filesystem::path> inputs;
    std::size_t triangles = 0;
    for (std::size_t i = 0; i < a->meshes.size(); ++i) {
      LoadedMesh m = load(a->meshes[i]);
      inputs.push_back(m.path);
      drawn.push_back(render::to_render_mesh(m.mesh, m.read.face_colors, palette[i % std::size(palette)]));
      triangles += drawn.back().triangles.size();
    }
    check_outputs({a->out, a->json}, inputs);
    render::render_png(drawn, opt, a->out, inputs);
    std::cout << "wrote " << a->out << " (" << opt.size << "x" << opt.size << ", " << triangles << " triangles, view "
              << render::to_string(opt.view) << ")\n";
    if (!a->json.empty()) {
      Json j;
      j["output"] = a->out;
      j["meshes"] = a->meshes;
      j["triangles"] = triangles;
      j["view"] = render::to_string(opt.view);
      j["size"] = opt.size;
      j["seconds"] = seconds_since(t0);
      write_json(a->json, j, inputs);
    }
    status = 0;
  });
}

void add_select(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("select",
                                 "Resolve a face selection on a mesh: count it, write its face indices, "
                                 "or write the mesh with the selection coloured");
  exit_statuses(cmd, {{0, "the selection was resolved (and written)"}, {1, "bad input (a file that cannot be read or written, a bad option, an empty selection); one line on stderr says what was wrong"}});
  struct Args {
    std::string mesh, selection, out, faces_out, json;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("MESH", a->mesh, "mesh file")->required();
  cmd->add_option("--select,-s", a->selection, "box:x0,y0,z0,x1,y1,z1 | sphere:x,y,z,r | faces:FILE | segment:x,y,z")
      ->required();
  cmd->add_option("-o,--output", a->out, "write the mesh with selected faces orange (.ply keeps the colours)");
  cmd->add_option("--faces-out", a->faces_out, "write the selected face indices, one per line");
  add_json_option(cmd, a->json);
  cmd->callback([a, &status] {
    const auto t0 = std::chrono::steady_clock::now();
    const Selection selection = parse_selection(a->selection);
    LoadedMesh m = load(a->mesh);
    std::vector<std::filesystem::path> inputs{m.path};
    if (auto* fl = std::get_if<FaceListSelection>(&selection)) inputs.emplace_back(fl->source);
    check_outputs({a->out, a->faces_out, a->json}, inputs);
    SelectionOptions so;
    so.progress = terminal_progress();
    const auto picked = select_faces(m.mesh, selection, so, "'" + a->mesh + "'");
    std::cout << "selected " << picked.size() << " of " << m.mesh.number_of_faces() << " faces\n";
    if (!a->out.empty()) {
      WriteOptions wo;
      wo.inputs = inputs;
      wo.face_colors.assign(m.mesh.number_of_faces(), Rgb{200, 200, 205});
      for (std::size_t f : picked) wo.face_colors[f] = Rgb{235, 120, 40};
      write_mesh(a->out, m.mesh, wo);
      std::cout << "wrote " << a->out << "\n";
    }
    if (!a->faces_out.empty()) {
      io::write_file_atomically(
          a->faces_out,
          [&](std::ostream& os) {
            for (std::size_t f : picked) os << f << '\n';
          },
          inputs);
      std::cout << "wrote " << a->faces_out << "\n";
    }
    if (!a->json.empty()) {
      Json j;
      j["file"] = a->mesh;
      j["selection"] = to_string(selection);
      j["selected_faces"] = picked.size();
      j["faces"] = m.mesh.number_of_faces();
      j["seconds"] = seconds_since(t0);
      write_json(a->json, j, inputs);
    }
    status = 0;
  });
}

void add_transform(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("transform",
                                 "Move a mesh (translate, rotate, scale, mirror, matrix; composed left "
                                 "to right) and write the copy; also converts between formats");
  exit_statuses(cmd, {{0, "the moved copy was written"}, {1, bad_input}});
  struct Args {
    std::string mesh, transform, out, json;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("MESH", a->mesh, "mesh file")->required();
  cmd->add_option("--transform,-t", a->transform,
                  "translate:x,y,z ; rotate:ax,ay,az,deg[,cx,cy,cz] ; scale:s[,cx,cy,cz] ; "
                  "mirror:nx,ny,nz[,px,py,pz] ; matrix:m00,...,m23 (joined by ';')");
  cmd->add_option("-o,--output", a->out, "the moved mesh (.off .obj .ply)")->required();
  add_json_option(cmd, a->json);
  cmd->callback([a, &status] {
    const Transform t = a->transform.empty() ? Transform() : parse_transform(a->transform);
    LoadedMesh m = load(a->mesh);
    const std::vector<std::filesystem::path> inputs{m.path};
    check_outputs({a->out, a->json}, inputs);
    // A move that sends a point beyond what can be measured, or that rounding turns into
    // another shape (1e17 + x loses a model of size 1), is refused, not written. The shape is
    // checked for moves that turn and scale without shear: the point farthest from the first
    // must stay that far times the scale, to a millionth.
    const auto& a4 = t.matrix();
    const double s2 = (a4[0] * a4[0] + a4[4] * a4[4] + a4[8] * a4[8] + a4[1] * a4[1] + a4[5] * a4[5] + a4[9] * a4[9] +
                       a4[2] * a4[2] + a4[6] * a4[6] + a4[10] * a4[10]) / 3;
    bool similarity = s2 > 0;
    for (int r = 0; r < 3 && similarity; ++r)
      for (int c = 0; c < 3; ++c) {
        const double dot = a4[r] * a4[c] + a4[4 + r] * a4[4 + c] + a4[8 + r] * a4[8 + c];
        similarity = similarity && std::abs(dot - (r == c ? s2 : 0.0)) <= 1e-9 * s2;
      }
    const auto first = *m.mesh.vertices().begin();
    auto far = first;
    double d_far = 0;
    for (auto v : m.mesh.vertices())
      if (const double d = CGAL::squared_distance(m.mesh.point(first), m.mesh.point(v)); d > d_far) d_far = d, far = v;
    transform_mesh(m.mesh, t);
    for (auto v : m.mesh.vertices()) {
      const Point_3& p = m.mesh.point(v);
      if (!(std::abs(p.x()) <= kLargestCoordinate && std::abs(p.y()) <= kLargestCoordinate &&
            std::abs(p.z()) <= kLargestCoordinate))
        throw Error(ErrorCategory::invalid_argument,
                    "transform: the move sends point " + std::to_string(v.idx()) +
                        " beyond 1e18 in magnitude, the largest graft reads",
                    "give a smaller move");
    }
    const double want = std::sqrt(s2 * d_far),
                 got = std::sqrt(CGAL::squared_distance(m.mesh.point(first), m.mesh.point(far)));
    if (similarity && d_far > 0 && !(std::abs(got - want) <= 1e-6 * want))
      throw Error(ErrorCategory::invalid_argument,
                  "transform: the move loses the model's shape in rounding (its size is lost beside the distance "
                  "it is moved by)",
                  "give a smaller move, or move the model in steps that keep it near the origin");
    WriteOptions wo;
    wo.inputs = inputs;
    wo.face_colors = m.read.face_colors;
    write_mesh(a->out, m.mesh, wo);
    const auto& m4 = t.matrix4();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) std::printf("%s% .9g", c ? " " : "", m4[4 * r + c]);
      std::printf("\n");
    }
    std::cout << "wrote " << a->out << "\n";
    if (!a->json.empty()) {
      Json j;
      j["file"] = a->mesh;
      j["output"] = a->out;
      j["matrix"] = m4;
      j["reverses_orientation"] = t.reverses_orientation();
      write_json(a->json, j, inputs);
    }
    status = 0;
  });
}

void add_align(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("align", "Place mesh B so that a part of it lies on a part of mesh A (PCA, then ICP)");
  exit_statuses(cmd, {{0, "aligned: B's part lies on A's part, and no clearly different placement fits as well"},
                      {1, bad_input},
                      {4, "B placed and written, but rough (too much of B's part is off A) or ambiguous "
                          "(another placement fits about as well); the status line says which"}});
  struct Args {
    std::string a, b, part_a, part_b, out, json;
    bool scale = false, mirror = false;
  };
  auto x = std::make_shared<Args>();
  cmd->add_option("A", x->a, "the fixed mesh")->required();
  cmd->add_option("B", x->b, "the mesh to move")->required();
  cmd->add_option("--part-a", x->part_a, "selection on A (default: all of A)");
  cmd->add_option("--part-b", x->part_b, "selection on B (default: all of B)");
  cmd->add_flag("--scale", x->scale, "also find a uniform scale");
  cmd->add_flag("--allow-mirror", x->mirror, "also try mirrored placements");
  cmd->add_option("-o,--output", x->out, "write B moved by the transform (.off .obj .ply)");
  add_json_option(cmd, x->json);
  cmd->callback([x, &status] {
    const auto t0 = std::chrono::steady_clock::now();
    const auto sel_a =
        x->part_a.empty() ? std::optional<Selection>() : std::optional<Selection>(parse_selection(x->part_a));
    const auto sel_b =
        x->part_b.empty() ? std::optional<Selection>() : std::optional<Selection>(parse_selection(x->part_b));
    LoadedMesh a = load(x->a), b = load(x->b);
    std::vector<std::filesystem::path> inputs{a.path, b.path};
    for (const auto* sel : {&sel_a, &sel_b})
      if (*sel)
        if (auto* fl = std::get_if<FaceListSelection>(&**sel)) inputs.emplace_back(fl->source);
    check_outputs({x->out, x->json}, inputs);
    SelectionOptions so;
    so.progress = terminal_progress();
    const auto pa = sel_a ? select_faces(a.mesh, *sel_a, so, "A '" + x->a + "'") : std::vector<std::size_t>{};
    const auto pb = sel_b ? select_faces(b.mesh, *sel_b, so, "B '" + x->b + "'") : std::vector<std::size_t>{};
    AlignOptions opt;
    opt.with_scale = x->scale;
    opt.allow_mirror = x->mirror;
    opt.progress = terminal_progress();
    const AlignResult r = align_parts(a.mesh, pa, b.mesh, pb, opt);
    const auto m4 = r.transform.matrix4();
    for (int i = 0; i < 4; ++i) {
      for (int c = 0; c < 4; ++c) std::printf("%s% .12g", c ? " " : "", m4[4 * i + c]);
      std::printf("\n");
    }
    if (r.cancelled) throw Error(ErrorCategory::cancelled, "align: cancelled");
    std::printf("status: %s\nsurface_fit: %.6f\nscore: %.6f\nrunner_up: %.6f\n", to_string(r.status), r.surface_fit,
                r.score, r.runner_up);
    std::printf("rms: %.9g\ninlier_fraction: %.6f\niterations: %d\nconverged: %s\nscale: %.9g\nmirrored: %s\n", r.rms,
                r.fitness, r.iterations, r.converged ? "true" : "false", r.scale, r.mirrored ? "true" : "false");
    if (!x->out.empty()) {
      transform_mesh(b.mesh, r.transform);
      WriteOptions wo;
      wo.inputs = inputs;
      wo.face_colors = b.read.face_colors;
      write_mesh(x->out, b.mesh, wo);
      std::cout << "wrote " << x->out << "\n";
    }
    if (!x->json.empty()) {
      Json j;
      j["a"] = x->a;
      j["b"] = x->b;
      j["matrix"] = m4;
      j["status"] = to_string(r.status);
      j["surface_fit"] = r.surface_fit;
      j["score"] = r.score;
      if (std::isfinite(r.runner_up)) j["runner_up"] = r.runner_up;
      j["rms"] = r.rms;
      j["inlier_fraction"] = r.fitness;
      j["iterations"] = r.iterations;
      j["converged"] = r.converged;
      j["scale"] = r.scale;
      j["mirrored"] = r.mirrored;
      j["hypotheses"] = r.hypotheses;
      j["ms_pca"] = 1e3 * r.seconds_pca;
      j["ms_coarse"] = 1e3 * r.seconds_coarse;
      j["ms_fine"] = 1e3 * r.seconds_fine;
      j["seconds"] = seconds_since(t0);
      write_json(x->json, j, inputs);
    }
    if (r.status != AlignStatus::aligned)
      std::fprintf(stderr, "graft align: %s: %.1f%% of B's part lies within %.3g%% of its size from A%s\n",
                   to_string(r.status), 100 * r.surface_fit, 100 * AlignOptions().fit_tolerance,
                   r.status == AlignStatus::ambiguous ? ", and another placement fits about as well" : "");
    status = r.status == AlignStatus::aligned ? 0 : 4;
  });
}

namespace {
std::array<double, 6> parse_box(const std::string& text) {
  std::array<double, 6> b{};
  std::istringstream is(text);
  char comma = 0;
  for (int i = 0; i < 6; ++i)
    if (!(is >> b[i]) || (i < 5 && !(is >> comma && comma == ',')))
      throw Error(ErrorCategory::invalid_argument, "--volume '" + text + "' is not x0,y0,z0,x1,y1,z1");
  return b;
}
}  // namespace

void add_compose(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("compose",
                                 "Compose two placed meshes: keep the selected parts, join them where the "
                                 "models are closest (minimal cut in a voxel grid), stitch one mesh");
  exit_statuses(cmd, {{0, "a clean result: closed when both models are, no new crossing faces, over 99% of its vertices on the models"},
                      {4, "a result was written but breaks that (status open_seam, self_intersecting, capped or split, with the counts)"},
                      {3, "no result was made (no_overlap, no_keep_a, no_keep_b, conflict)"},
                      {1, bad_input}});
  struct Args {
    std::string a, b, keep_a, keep_b, move_a, move_b, volume, out, labels_out, surface_out, json, format = "off";
    std::uint32_t resolution = 0;
    double voxel_size = 0;
    bool no_stitch = false;
    int smooth = 3;
    float cap_cost = ComposeOptions{}.cap_cost;
  };
  auto x = std::make_shared<Args>();
  cmd->add_option("A", x->a, "the first model")->required();
  cmd->add_option("B", x->b, "the second model")->required();
  cmd->add_option("--keep-a", x->keep_a, "faces of A the result must contain (a selection, in A's own coordinates)")
      ->required();
  cmd->add_option("--keep-b", x->keep_b, "faces of B the result must contain (in B's own coordinates)")->required();
  cmd->add_option("--move-a", x->move_a, "a transform applied to A after selecting");
  cmd->add_option("--move-b", x->move_b, "a transform applied to B after selecting");
  cmd->add_option("--volume", x->volume, "the transition volume x0,y0,z0,x1,y1,z1 (default: both models' box)");
  auto* res = cmd->add_option("--resolution", x->resolution, "voxels along the volume's longest side")
                  ->check(positive());
  cmd->add_option("--voxel-size", x->voxel_size, "the voxel side")->excludes(res)->check(positive());
  cmd->add_flag("--no-stitch", x->no_stitch, "write the two clipped models: -o is a prefix (PREFIX_a, PREFIX_b)");
  cmd->add_option("--format", x->format, "with --no-stitch: off, ply or obj")
      ->check(CLI::IsMember({"off", "ply", "obj"}));
  cmd->add_option("--smooth", x->smooth, "smoothing passes near the seam (default 3)")->check(non_negative());
  cmd->add_option("--cap-cost", x->cap_cost,
                  "the cut's weight of a voxel inside exactly one model, against 1 for a voxel one surface crosses "
                  "(default 1; 0: the paper's eq. 2)")
      ->check(CLI::Validator(
          [](std::string& v) {
            char* end = nullptr;
            const double w = std::strtod(v.c_str(), &end);
            if (end && *end == 0 && !v.empty() && w >= 0 && std::isfinite(w)) return std::string();
            return "it must be a number of at least 0 (0: the paper's eq. 2), not '" + v + "'";
          },
          "W>=0"));
  cmd->add_option("-o,--output", x->out, "the composed mesh (.ply: faces coloured by origin)")->required();
  cmd->add_option("--labels-out", x->labels_out, "write the voxel labels (text: a header, then one digit per voxel)");
  cmd->add_option("--surface-out", x->surface_out, "write the transition surface as a mesh");
  add_json_option(cmd, x->json);
  cmd->callback([x, &status] {
    const auto t0 = std::chrono::steady_clock::now();
    const Selection sel_a = parse_selection(x->keep_a), sel_b = parse_selection(x->keep_b);
    const Transform move_a = x->move_a.empty() ? Transform() : parse_transform(x->move_a);
    const Transform move_b = x->move_b.empty() ? Transform() : parse_transform(x->move_b);
    ComposeOptions opt;
    if (!x->volume.empty()) opt.volume = parse_box(x->volume);
    opt.resolution = x->resolution;
    opt.voxel_size = x->voxel_size;
    opt.stitch = !x->no_stitch;
    opt.smooth_iterations = x->smooth;
    opt.cap_cost = x->cap_cost;
    opt.keep_labels = !x->labels_out.empty();
    opt.keep_surface = !x->surface_out.empty();
    LoadedMesh a = load(x->a), b = load(x->b);
    std::vector<std::filesystem::path> inputs{a.path, b.path};
    for (const auto* sel : {&sel_a, &sel_b})
      if (auto* fl = std::get_if<FaceListSelection>(sel)) inputs.emplace_back(fl->source);
    const std::string out_a = x->no_stitch ? x->out + "_a." + x->format : x->out;
    const std::string out_b = x->no_stitch ? x->out + "_b." + x->format : std::string();
    check_outputs({out_a, out_b, x->labels_out, x->surface_out, x->json}, inputs);
    SelectionOptions so;
    so.progress = terminal_progress();
    const bool boxes = std::holds_alternative<BoxSelection>(sel_a) || std::holds_alternative<BoxSelection>(sel_b);
    const SurfaceMesh own_a = boxes ? a.mesh : SurfaceMesh(), own_b = boxes ? b.mesh : SurfaceMesh();
    auto keep_a = select_faces(a.mesh, sel_a, so, "A '" + x->a + "'");
    auto keep_b = select_faces(b.mesh, sel_b, so, "B '" + x->b + "'");
    transform_mesh(a.mesh, move_a);
    transform_mesh(b.mesh, move_b);
    opt.progress = terminal_progress();
    SurfaceMesh out, clipped_b;
    ComposeResult r = compose(a.mesh, keep_a, b.mesh, keep_b, opt, out, x->no_stitch ? &clipped_b : nullptr);
    bool split_for_boxes = false;
    if (r.status == ComposeStatus::conflict && boxes) {
      split_for_boxes = true;
      // A box keeps the surface inside it: long faces reaching across a keep box's sides
      // (a CAD model's) tied both models to one voxel. Split them to the voxel size (in each
      // model's own units: the moves may scale), select again and compose again.
      auto scale = [](const Transform& t) {
        const auto o = t.apply({0, 0, 0}), e = t.apply({1, 0, 0});
        return std::sqrt((e[0] - o[0]) * (e[0] - o[0]) + (e[1] - o[1]) * (e[1] - o[1]) + (e[2] - o[2]) * (e[2] - o[2]));
      };
      a.mesh = own_a, b.mesh = own_b;
      if (auto* box = std::get_if<BoxSelection>(&sel_a)) split_edges_across_box(a.mesh, box->min, box->max, r.grid.h / scale(move_a));
      if (auto* box = std::get_if<BoxSelection>(&sel_b)) split_edges_across_box(b.mesh, box->min, box->max, r.grid.h / scale(move_b));
      keep_a = select_faces(a.mesh, sel_a, so, "A '" + x->a + "'");
      keep_b = select_faces(b.mesh, sel_b, so, "B '" + x->b + "'");
      transform_mesh(a.mesh, move_a);
      transform_mesh(b.mesh, move_b);
      r = compose(a.mesh, keep_a, b.mesh, keep_b, opt, out, x->no_stitch ? &clipped_b : nullptr);
    }
    std::printf("status: %s\n", to_string(r.status));
    if (split_for_boxes) std::printf("split: faces across the keep boxes were split to the voxel size (a first try was a conflict)\n");
    if (r.status != ComposeStatus::composed) std::printf("reason: %s\n", r.message.c_str());
    std::printf("grid: %ux%ux%u (voxel %.6g)\n", r.grid.dims[0], r.grid.dims[1], r.grid.dims[2], r.grid.h);
    std::printf("voxels: %zu empty, %zu boundary, %zu intersection\ncut_cost: %.9g\n", r.voxel_kinds[0],
                r.voxel_kinds[1], r.voxel_kinds[2], r.cut_cost);
    if (r.status == ComposeStatus::composed || is_flawed(r.status)) {
      WriteOptions wo;
      wo.inputs = inputs;
      if (x->no_stitch) {
        write_mesh(out_a, out, wo);
        write_mesh(out_b, clipped_b, wo);
        std::cout << "wrote " << out_a << " and " << out_b << "\n";
      } else {
        const Rgb colour[3] = {{200, 200, 205}, {235, 120, 40}, {60, 130, 220}};  // A, B, seam
        for (auto o : r.face_origin) wo.face_colors.push_back(colour[static_cast<int>(o)]);
        write_mesh(out_a, out, wo);
        const MeshReport rep = inspect_mesh(out);
        std::printf("faces: %zu\nclosed: %s\nseam_loops: %zu\nopen_loops: %zu\nnew_self_intersections: %zu\n",
                    rep.faces, rep.closed ? "true" : "false", r.seam_loops, r.open_loops, r.new_self_intersections);
        std::cout << "wrote " << out_a << "\n";
      }
      if (!x->labels_out.empty()) {
        io::write_file_atomically(
            x->labels_out,
            [&](std::ostream& os) {
              os << "graft-voxel-labels 1\ndims " << r.grid.dims[0] << ' ' << r.grid.dims[1] << ' ' << r.grid.dims[2]
                 << "\norigin " << r.grid.origin[0] << ' ' << r.grid.origin[1] << ' ' << r.grid.origin[2] << "\nh "
                 << r.grid.h << "\n# one line per (y, z), x fastest; 0 = A, 1 = B\n";
              for (std::size_t i = 0; i < r.labels.size(); ++i)
                os << char('0' + r.labels[i]) << ((i + 1) % r.grid.dims[0] == 0 ? "\n" : "");
            },
            inputs);
        std::cout << "wrote " << x->labels_out << "\n";
      }
      if (!x->surface_out.empty()) {
        WriteOptions plain;
        plain.inputs = inputs;
        write_mesh(x->surface_out, r.transition_surface, plain);
        std::cout << "wrote " << x->surface_out << "\n";
      }
    }
    if (!x->json.empty()) {
      Json j = compose_json(r);
      j["a"] = x->a;
      j["b"] = x->b;
      j["split_for_boxes"] = split_for_boxes;
      j["seconds"] = seconds_since(t0);
      write_json(x->json, j, inputs);
    }
    // 0: a clean result; 4: a result written that breaks the guarantee; 3: none made.
    status = r.status == ComposeStatus::composed ? 0 : is_flawed(r.status) ? 4 : 3;
  });
}

}  // namespace graft::cli
