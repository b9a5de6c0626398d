# SPDX-License-Identifier: GPL-3.0-or-later
# A user's project: finds the installed graft package and calls it on a mesh file.
cmake_minimum_required(VERSION 3.25)
project(graft_consumer LANGUAGES CXX)
find_package(graft 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE graft::instances)
