// SPDX-License-Identifier: GPL-3.0-or-later
// The `graft` command. Each subcommand's help ends with its exit statuses (see exit_statuses in
// cli.h): 0 success; 1 bad input, with one line on stderr saying what was wrong; 3 an expected
// outcome without a result (no overlap, no match: the status says which); 4 a result that was
// written but breaks the guarantee (compose, deform, snap, fill-hole, restore, run). A run that
// ends with exit 1 writes nothing (unless the final renames themselves fail part-way: see
// io::OutputBatch::commit).
#include "cli.h"

#include <graft/core/config.h>
#include <graft/io/atomic_file.h>

#include <iostream>
#include <new>

int main(int argc, char** argv) {
  CLI::App app{"graft: compose triangle meshes out of parts of other meshes (built on CGAL)", "graft"};
  app.set_version_flag("--version", std::string("graft ") + GRAFT_VERSION_STRING);
  app.require_subcommand(1);
  app.fallthrough(false);
  int status = 1;
  graft::cli::add_info(app, status);
  graft::cli::add_render(app, status);
  graft::cli::add_select(app, status);
  graft::cli::add_transform(app, status);
  graft::cli::add_align(app, status);
  graft::cli::add_compose(app, status);
  graft::cli::add_cut(app, status);
  graft::cli::add_snap(app, status);
  graft::cli::add_fill_hole(app, status);
  graft::cli::add_restore(app, status);
  graft::cli::add_deform(app, status);
  graft::cli::add_run(app, status);
  // Whole or nothing: every output of the command is staged and renamed into place only when
  // it ends without an error (exit 0, 3 or 4); a signal removes the staged temporaries.
  graft::io::remove_temporaries_on_signals();
  graft::io::OutputBatch outputs;
  try {
    app.parse(argc, argv);
    outputs.commit();
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    if (what.empty()) what = e.get_name();
    std::cerr << "graft: error: " << what << " (see graft --help)\n";
    return 1;
  } catch (const graft::Error& e) {
    std::cerr << "graft: error: " << e.what() << '\n';
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "graft: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "graft: internal error: " << e.what() << " (please report it)\n";
    return 1;
  }
  return status;
}
