// The C99 controller runtime's sources (runtime/), compiled into the library
// (cmake/embed_files.cmake) and copied beside every exported table.
#pragma once
#include <string_view>

namespace trunkfes {

std::string_view controller_runtime_header();  // runtime/trunkfes_controller.h
std::string_view controller_runtime_source();  // runtime/trunkfes_controller.c

}  // namespace trunkfes
