# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(select_part select_part.cpp)
target_link_libraries(select_part PRIVATE graft_instances)
set_target_properties(select_part PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
