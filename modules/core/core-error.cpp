module;
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
module mimic.core;

namespace mimic::core {

std::string_view error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::invalid_argument:
      return "invalid_argument";
    case ErrorCode::not_found:
      return "not_found";
    case ErrorCode::io:
      return "io";
    case ErrorCode::corrupt:
      return "corrupt";
    case ErrorCode::version:
      return "version";
    case ErrorCode::mismatch:
      return "mismatch";
    case ErrorCode::numeric:
      return "numeric";
    case ErrorCode::unsupported:
      return "unsupported";
  }
  return "unknown";
}

Error Error::with_context(std::string where) const {
  Error copy = *this;
  copy.context.insert(copy.context.begin(), std::move(where));
  return copy;
}

std::string Error::describe() const {
  std::string line;
  for (const auto& where : context) {
    line += where;
    line += ": ";
  }
  line += message;
  return line;
}

Error make_error(ErrorCode code, std::string message) { return Error{code, std::move(message), {}}; }

void abort_expected_access(bool wanted_value, const Error* held) {
  if (wanted_value && held != nullptr) {
    std::fprintf(stderr, "mimic: Expected::value() called on an error: %s\n", held->describe().c_str());
  } else {
    std::fprintf(stderr, "mimic: Expected::error() called on a value\n");
  }
  std::abort();
}

}  // namespace mimic::core
