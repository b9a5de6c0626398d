// SPDX-License-Identifier: GPL-3.0-or-later
// The seam's strips between the cut curves (composition stage 5b), compiled here once.
#include <graft/composition/seam_strip_impl.h>
