// SPDX-License-Identifier: GPL-3.0-or-later
// Build configuration shared by every graft header.
#pragma once

// graft is used in one of two ways:
//  - linked with graft::instances (the default): the heavy templates are compiled once for
//    graft::SurfaceMesh in that library. Declaring headers announce those instantiations with
//    `extern template`, so a file that includes an *_impl.h header (to use another mesh type,
//    say CGAL::Polyhedron_3) does not compile them again.
//  - header-only, with graft::graft alone: define GRAFT_HEADER_ONLY and include the *_impl.h
//    headers of what you use; everything is then instantiated in your own files.
#if defined(GRAFT_HEADER_ONLY)
#define GRAFT_EXTERN_TEMPLATES 0
#else
#define GRAFT_EXTERN_TEMPLATES 1
#endif

#define GRAFT_VERSION_MAJOR 0
#define GRAFT_VERSION_MINOR 1
#define GRAFT_VERSION_PATCH 0
#define GRAFT_VERSION_STRING "0.1.0"
