// SPDX-License-Identifier: GPL-3.0-or-later
// The renderer's definitions, compiled once into graft::instances.
#include <graft/render/render_impl.h>
