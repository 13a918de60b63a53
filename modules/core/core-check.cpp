module;
#include <cstdio>
#include <cstdlib>
#include <source_location>
#include <string_view>
module mimic.core;

namespace mimic::core {

void fail(std::string_view what, std::source_location where) {
  std::fprintf(stderr, "mimic: check failed in %s (%s:%u): %.*s\n", where.function_name(), where.file_name(),
               static_cast<unsigned>(where.line()), static_cast<int>(what.size()), what.data());
  std::fflush(stderr);
  std::abort();
}

}  // namespace mimic::core
