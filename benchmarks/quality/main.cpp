// SPDX-License-Identifier: GPL-3.0-or-later
// graft_quality: runs the quality corpus through the graft command and writes the scoreboard.
//
//   graft_quality [--family NAME]... [--every K] [--out DIR] [--graft PATH] [--data DIR]
//                 [--floors FILE] [--no-pictures] [--timeout S]
//
// Writes DIR/report.md (one row per family: cases, succeeded, lied, median time),
// DIR/report.json (every case with its measured figures; no clock readings, so the same
// command gives the same file byte for byte), DIR/times.json (each case's seconds) and
// DIR/failures/<family>/<case>.png (input and output side by side, the problem marked).
// With --floors, exits 1 when a family succeeds in fewer cases than its recorded floor.
#include "quality.h"

#include <graft/render/render.h>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>

#ifndef GRAFT_SAMPLE_DATA_DIR
#define GRAFT_SAMPLE_DATA_DIR "build/data/meshes"
#endif

namespace graft::quality {
namespace {

using Json = nlohmann::ordered_json;

struct Args {
  std::vector<std::string> families;
  int every = 1;
  fs::path out = "out/quality", graft, data = GRAFT_SAMPLE_DATA_DIR, floors;
  bool pictures = true;
  int timeout = 300;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "graft_quality: %s\n"
               "usage: graft_quality [--family NAME]... [--every K] [--out DIR] [--graft PATH] [--data DIR]\n"
               "                     [--floors FILE] [--no-pictures] [--timeout SECONDS]\n"
               "families: snap compose fill restore align cut (default: all)\n",
               why.c_str());
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(s + " needs a value");
      return argv[++i];
    };
    if (s == "--family") {
      const std::string f = value();
      const auto& names = family_names();
      if (std::find(names.begin(), names.end(), f) == names.end()) usage("no family '" + f + "'");
      a.families.push_back(f);
    } else if (s == "--every") {
      try {
        a.every = std::stoi(value());
      } catch (...) {
        usage("--every needs a whole number");
      }
      if (a.every < 1) usage("--every must be at least 1");
    } else if (s == "--out") a.out = value();
    else if (s == "--graft") a.graft = value();
    else if (s == "--data") a.data = value();
    else if (s == "--floors") a.floors = value();
    else if (s == "--no-pictures") a.pictures = false;
    else if (s == "--timeout") a.timeout = std::max(1, std::atoi(value().c_str()));
    else if (s == "-h" || s == "--help") usage("the quality scoreboard");
    else usage("unknown argument '" + s + "'");
  }
  if (a.families.empty()) a.families = family_names();
  if (a.graft.empty()) {
    std::error_code ec;
    a.graft = fs::read_symlink("/proc/self/exe", ec).parent_path() / "graft";
  }
  if (!fs::exists(a.graft)) usage("the graft command is not at " + a.graft.string() + " (give --graft)");
  if (!fs::exists(a.data / "cow.off")) usage("CGAL's sample meshes are not in " + a.data.string() + " (give --data)");
  return a;
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs graft with `args` in `dir`; returns the exit code (124: timed out, 128+n: killed by n).
int run(const Args& a, const fs::path& dir, const std::vector<std::string>& args) {
  std::string cmd = "cd " + quote(dir.string()) + " && timeout -k 10 " + std::to_string(a.timeout) + " " +
                    quote(fs::absolute(a.graft).string());
  for (const auto& s : args) cmd += " " + quote(s);
  {  // the command as run, to repeat a case by hand
    std::ofstream(dir / "command.sh") << cmd << "\n";
  }
  cmd += " >stdout.txt 2>stderr.txt </dev/null";
  const int st = std::system(cmd.c_str());
  if (st == -1) return -1;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

// ---------------------------------------------------------------------------------------------
// The picture of a failing case: the inputs on the left, the outputs on the right, with the
// output's border faces red and its crossing faces magenta.
void picture(const Case& c, const Outcome& o, const fs::path& path) {
  std::vector<render::RenderMesh> meshes;
  std::vector<Vec3> all_in, all_out;
  std::vector<Soup> ins, outs;
  for (const auto& f : o.inputs) try {
      ins.push_back(read_soup(f));
    } catch (...) {
    }
  for (const auto& f : o.outputs) try {
      outs.push_back(read_soup(f));
    } catch (...) {
    }
  for (const auto& s : ins) all_in.insert(all_in.end(), s.points.begin(), s.points.end());
  for (const auto& s : outs) all_out.insert(all_out.end(), s.points.begin(), s.points.end());
  if (all_in.empty()) return;
  const Box bi = box_of(all_in);
  const Box bo = all_out.empty() ? bi : box_of(all_out);
  // Side by side along the iso view's screen right, (1, 0, -1) / sqrt(2).
  const double gap = 0.6 * std::max(diagonal_of(bi), diagonal_of(bo));
  const double r = 1 / std::sqrt(2.0);
  auto add_soup = [&](const Soup& s, double shift, render::Rgb base, const Shape* marks) {
    render::RenderMesh rm;
    for (const auto& p : s.points) rm.points.push_back({p[0] + shift * r, p[1], p[2] - shift * r});
    std::vector<char> red(s.faces.size(), 0), magenta(s.faces.size(), 0);
    if (marks) {
      std::map<std::pair<std::size_t, std::size_t>, int> edges;
      for (const auto& f : s.faces)
        for (std::size_t i = 0; i < f.size(); ++i)
          ++edges[std::minmax(f[i], f[(i + 1) % f.size()])];
      for (std::size_t k = 0; k < s.faces.size(); ++k)
        for (std::size_t i = 0; i < s.faces[k].size(); ++i)
          if (edges[std::minmax(s.faces[k][i], s.faces[k][(i + 1) % s.faces[k].size()])] != 2) red[k] = 1;
      for (auto f : crossing_faces(*marks)) magenta[f] = 1;
    }
    for (std::size_t k = 0; k < s.faces.size(); ++k) {
      const auto& f = s.faces[k];
      for (std::size_t i = 1; i + 1 < f.size(); ++i) {
        rm.triangles.push_back(
            {static_cast<std::uint32_t>(f[0]), static_cast<std::uint32_t>(f[i]), static_cast<std::uint32_t>(f[i + 1])});
        rm.face_colors.push_back(magenta[k] ? render::Rgb{220, 0, 220} : red[k] ? render::Rgb{230, 30, 30} : base);
      }
    }
    if (!rm.triangles.empty()) meshes.push_back(std::move(rm));
  };
  const std::vector<render::Rgb> in_colors{{170, 185, 205}, {205, 190, 160}};
  const std::vector<render::Rgb> out_colors{{200, 200, 200}, {150, 200, 160}};
  for (std::size_t i = 0; i < ins.size(); ++i) add_soup(ins[i], 0, in_colors[i % 2], nullptr);
  const double shift = (bi[3] - bi[0] + bi[5] - bi[2]) * r + gap;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    const Shape sh = measure(outs[i]);
    add_soup(outs[i], shift, out_colors[i % 2], &sh);
  }
  // Markers (a reference loop, a stroke) as small octahedra, on both sides.
  if (!o.markers.empty()) {
    render::RenderMesh rm;
    rm.color = {255, 170, 0};
    const double h = 0.008 * diagonal_of(bi);
    for (double at : {0.0, shift})
      for (const auto& p : o.markers) {
        const auto base = static_cast<std::uint32_t>(rm.points.size());
        const Vec3 c{p[0] + at * r, p[1], p[2] - at * r};
        for (int k = 0; k < 3; ++k)
          for (double sgn : {-1.0, 1.0}) {
            Vec3 q = c;
            q[k] += sgn * h;
            rm.points.push_back(q);
          }
        // corners: 0,1 = -x,+x; 2,3 = -y,+y; 4,5 = -z,+z
        for (std::uint32_t x : {0u, 1u})
          for (std::uint32_t y : {2u, 3u})
            for (std::uint32_t z : {4u, 5u}) rm.triangles.push_back({base + x, base + y, base + z});
      }
    meshes.push_back(std::move(rm));
  }
  if (meshes.empty()) return;
  render::RenderOptions ro;
  ro.size = 640;
  fs::create_directories(path.parent_path());
  render::render_png(meshes, ro, path);
  (void)c;
}

// ---------------------------------------------------------------------------------------------
struct Row {
  std::size_t cases = 0, succeeded = 0, lied = 0;
  std::vector<double> seconds;
  std::map<std::string, std::size_t> reasons;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The failure's kind, without its numbers (for the report's summary).
std::string kind_of(const std::string& failure) {
  std::string k;
  bool digits = false, quoted = false;
  for (char ch : failure) {
    if (ch == '\'') {  // names in quotes (a model, a file) are dropped too
      if (!quoted) k += "'...'";
      quoted = !quoted;
      continue;
    }
    if (quoted) continue;
    const bool d = std::isdigit(static_cast<unsigned char>(ch)) || ch == '.';
    if (d && !digits) k += 'N';
    if (!d) k += ch;
    digits = d;
  }
  if (k.rfind("chose ", 0) == 0) return "chose another model";
  return k;
}

struct Floor {
  int every = 0;
  std::size_t cases = 0, succeeded = 0;
};

std::map<std::string, Floor> read_floors(const fs::path& path) {
  std::map<std::string, Floor> floors;
  std::istringstream is(read_text(path));
  for (std::string line; std::getline(is, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string family;
    Floor f;
    if (ls >> family >> f.every >> f.cases >> f.succeeded) floors[family] = f;
  }
  return floors;
}

int main_quality(int argc, char** argv) {
  const Args args = parse(argc, argv);
  const fs::path work = args.out / "cases";
  fs::create_directories(work);
  std::error_code ec;
  fs::remove_all(args.out / "failures", ec);
  const bool tty = isatty(2);
  std::fprintf(stderr, "graft_quality: loading the corpus from %s\n", args.data.string().c_str());
  Corpus corpus = load_corpus(args.data, fs::absolute(work));

  std::vector<Case> cases;
  std::map<std::string, std::size_t> listed;
  for (const auto& f : args.families) {
    std::vector<Case> all = make_cases(corpus, f);
    listed[f] = all.size();
    for (std::size_t i = 0; i < all.size(); i += static_cast<std::size_t>(args.every)) cases.push_back(std::move(all[i]));
  }
  std::fprintf(stderr, "graft_quality: %zu cases (every %d of %zu)\n", cases.size(), args.every,
               [&] {
                 std::size_t n = 0;
                 for (const auto& [f, k] : listed) n += k;
                 return n;
               }());

  std::map<std::string, Row> rows;
  Json report = Json::object(), times = Json::object();
  report["every"] = args.every;
  Json jcases = Json::array();
  const auto t_start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < cases.size(); ++i) {
    Case& c = cases[i];
    Outcome o;
    try {
      fs::remove_all(c.dir, ec);
      fs::create_directories(c.dir);
      c.prepare();
      const auto t0 = std::chrono::steady_clock::now();
      o.exit_code = run(args, c.dir, c.command());
      o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      c.judge(o);
    } catch (const std::exception& e) {
      o.success = false;
      o.failure = std::string("harness: ") + e.what();
    }
    if (!o.success && o.failure.empty()) o.failure = "failed";
    if (!o.success && o.exit_code != 0 && o.outputs.empty()) {
      // Say what the command said: its status, or the first line of its error.
      std::string said = o.status;
      if (said.empty()) {
        std::istringstream err(read_text(c.dir / "stderr.txt"));
        std::getline(err, said);
        if (said.rfind("graft: error: ", 0) == 0) said = said.substr(14);
        if (said.size() > 90) said = said.substr(0, 90) + "...";
      }
      o.failure += " (exit " + std::to_string(o.exit_code) + (said.empty() ? "" : ": " + said) + ")";
    }
    if (o.success) o.failure.clear();
    if (o.exit_code == 124) o.failure = "timed out after " + std::to_string(args.timeout) + " s";
    o.lied = o.exit_code == 0 && !o.success;
    Row& row = rows[c.family];
    ++row.cases;
    row.succeeded += o.success;
    row.lied += o.lied;
    row.seconds.push_back(o.seconds);
    if (!o.success) ++row.reasons[kind_of(o.failure)];
    Json j;
    j["family"] = c.family;
    j["case"] = c.name;
    j["exit_code"] = o.exit_code;
    j["status"] = o.status;
    j["success"] = o.success;
    j["lied"] = o.lied;
    if (!o.success) j["failure"] = o.failure;
    Json fig = Json::object();
    for (const auto& [k, v] : o.figures) fig[k] = v;
    j["figures"] = fig;
    jcases.push_back(j);
    times[c.family + "/" + c.name] = o.seconds;
    if (!o.success && args.pictures) try {
        std::string file = c.name;
        std::replace(file.begin(), file.end(), '/', '_');
        picture(c, o, args.out / "failures" / c.family / (file + ".png"));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "\ngraft_quality: no picture of %s: %s\n", c.name.c_str(), e.what());
      }
    // Progress.
    const double done = static_cast<double>(i + 1) / cases.size();
    const int width = 30, fill = static_cast<int>(done * width);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const double left = elapsed / done - elapsed;
    char line[512];
    std::snprintf(line, sizeof line, "[%s%s] %zu/%zu  %3.0f s left  %-8s %-32s %s", std::string(fill, '#').c_str(),
                  std::string(width - fill, '.').c_str(), i + 1, cases.size(), left, c.family.c_str(),
                  c.name.substr(0, 32).c_str(), o.success ? "ok" : ("FAIL: " + o.failure).substr(0, 50).c_str());
    if (tty) std::fprintf(stderr, "\r%-150s", line);
    else if ((i + 1) % std::max<std::size_t>(1, cases.size() / 20) == 0 || i + 1 == cases.size())
      std::fprintf(stderr, "%s\n", line);
    // Keep memory flat: the case's closures hold their reference data.
    c.prepare = nullptr, c.judge = nullptr, c.command = nullptr;
  }
  if (tty) std::fprintf(stderr, "\n");
  report["cases"] = jcases;

  // report.md
  std::ostringstream md;
  md << "# graft quality scoreboard\n\n";
  md << "Every case is judged from the files the `graft` command wrote, by graft_quality's own checks.\n";
  if (args.every > 1) md << "A sample: every " << args.every << "th case of each family.\n";
  md << "\n| family | cases | succeeded | lied | median time (s) |\n|---|---|---|---|---|\n";
  Json summary = Json::object();
  for (const auto& f : args.families) {
    const Row& r = rows[f];
    md << "| " << f << " | " << r.cases << " | " << r.succeeded << " | " << r.lied << " | " << std::fixed
       << std::setprecision(2) << median(r.seconds) << " |\n";
    summary[f] = {{"cases", r.cases}, {"succeeded", r.succeeded}, {"lied", r.lied}};
  }
  report["summary"] = summary;
  md << "\n\"lied\": the command exited 0 (success) on a case that fails the measure.\n\n## Why cases failed\n\n";
  for (const auto& f : args.families) {
    const Row& r = rows[f];
    if (r.reasons.empty()) continue;
    std::vector<std::pair<std::size_t, std::string>> rs;
    for (const auto& [k, n] : r.reasons) rs.emplace_back(n, k);
    std::sort(rs.begin(), rs.end(), [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
    md << "- **" << f << "**: ";
    for (std::size_t i = 0; i < rs.size(); ++i) md << (i ? "; " : "") << rs[i].second << " (" << rs[i].first << ")";
    md << "\n";
  }
  write_text(args.out / "report.md", md.str());
  write_text(args.out / "report.json", report.dump(1) + "\n");
  write_text(args.out / "times.json", times.dump(1) + "\n");
  std::cout << md.str();
  std::fprintf(stderr, "graft_quality: wrote %s\n", (args.out / "report.md").string().c_str());

  if (args.floors.empty()) return 0;
  int rc = 0;
  const auto floors = read_floors(args.floors);
  for (const auto& f : args.families) {
    const auto it = floors.find(f);
    const Row& r = rows[f];
    if (it == floors.end() || it->second.every != args.every) {
      std::printf("floor: %s has no floor for --every %d in %s\n", f.c_str(), args.every, args.floors.c_str());
      rc = 1;
      continue;
    }
    if (it->second.cases != r.cases) {
      std::printf("floor: %s has %zu cases, the floor was recorded for %zu: record it again\n", f.c_str(), r.cases,
                  it->second.cases);
      rc = 1;
    } else if (r.succeeded < it->second.succeeded) {
      std::printf("floor: %s succeeded in %zu of %zu cases, below its floor of %zu\n", f.c_str(), r.succeeded, r.cases,
                  it->second.succeeded);
      rc = 1;
    } else {
      std::printf("floor: %s %zu of %zu (floor %zu)%s\n", f.c_str(), r.succeeded, r.cases, it->second.succeeded,
                  r.succeeded > it->second.succeeded ? ": above the floor, raise it" : "");
    }
  }
  return rc;
}

}  // namespace
}  // namespace graft::quality

int main(int argc, char** argv) {
  try {
    return graft::quality::main_quality(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "graft_quality: %s\n", e.what());
    return 2;
  }
}
