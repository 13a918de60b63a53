module;
#include <source_location>
#include <string_view>
export module mimic.core:check;

export namespace mimic::core {

/// Aborts with "mimic: check failed in <function> (<file>:<line>): <what>" unless `ok`.
/// For misuse (bad shapes, stale handles), not for recoverable errors (use Expected).
inline void check(bool ok, std::string_view what, std::source_location where = std::source_location::current());

/// Always aborts with the same message format as check().
[[noreturn]] void fail(std::string_view what, std::source_location where = std::source_location::current());

inline void check(bool ok, std::string_view what, std::source_location where) {
  if (!ok) [[unlikely]]
    fail(what, where);
}

}  // namespace mimic::core
