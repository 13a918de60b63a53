module;
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>
module mimic.checkpoint;

import mimic.core;

namespace mimic::checkpoint {

namespace {

using Json = nlohmann::json;

std::string short_dump(const Json& j) {
  std::string s = j.dump();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

// The first place two JSON documents differ, as "at /path: file has X, expected Y", so a
// mismatch message points at the field instead of dumping two whole documents.
std::optional<std::string> first_difference(const Json& got, const Json& want, const std::string& path) {
  if (got.type() != want.type() && !(got.is_number() && want.is_number()))
    return "at " + (path.empty() ? "/" : path) + ": file has " + short_dump(got) + ", expected " + short_dump(want);
  if (got.is_object()) {
    for (const auto& [key, value] : want.items()) {
      if (!got.contains(key)) return "at " + path + "/" + key + ": missing in file, expected " + short_dump(value);
      if (auto d = first_difference(got.at(key), value, path + "/" + key)) return d;
    }
    for (const auto& [key, value] : got.items())
      if (!want.contains(key)) return "at " + path + "/" + key + ": file has unexpected " + short_dump(value);
    return std::nullopt;
  }
  if (got.is_array()) {
    if (got.size() != want.size())
      return "at " + (path.empty() ? "/" : path) + ": file has " + std::to_string(got.size()) + " entries, expected " +
             std::to_string(want.size());
    for (std::size_t i = 0; i < got.size(); ++i)
      if (auto d = first_difference(got[i], want[i], path + "/" + std::to_string(i))) return d;
    return std::nullopt;
  }
  if (got != want)
    return "at " + (path.empty() ? "/" : path) + ": file has " + short_dump(got) + ", expected " + short_dump(want);
  return std::nullopt;
}

core::Error mismatch(const std::string& what) {
  return core::make_error(core::ErrorCode::mismatch, "architecture mismatch: " + what);
}

}  // namespace

core::Expected<void> expect_architecture(const Checkpoint& ckpt, const ArchitectureExpectation& expected) {
  if (!expected.architecture.empty()) {
    const Json want = Json::parse(expected.architecture, nullptr, /*allow_exceptions=*/false);
    core::check(!want.is_discarded(), "expect_architecture: the expected architecture is not valid JSON");
    const Json got = Json::parse(ckpt.architecture, nullptr, /*allow_exceptions=*/false);
    if (got.is_discarded()) return mismatch("the stored architecture is not valid JSON");
    if (auto d = first_difference(got, want, "")) return mismatch("architecture description differs " + *d);
  }
  if (!expected.parameters.empty()) {
    std::map<std::string, const TensorSpec*> want;
    for (const auto& spec : expected.parameters) want[spec.name] = &spec;
    for (const auto& t : ckpt.parameters) {
      auto it = want.find(t.name);
      if (it == want.end()) return mismatch("unexpected parameter '" + t.name + "' " + shape_string(t.shape));
      if (t.shape != it->second->shape)
        return mismatch("parameter '" + t.name + "' has shape " + shape_string(t.shape) + ", expected " +
                        shape_string(it->second->shape));
      if (t.dtype != it->second->dtype)
        return mismatch("parameter '" + t.name + "' is " + std::string(dtype_name(t.dtype)) + ", expected " +
                        std::string(dtype_name(it->second->dtype)));
      want.erase(it);
    }
    if (!want.empty()) {
      return mismatch("missing parameter '" + want.begin()->first + "'" +
                      (want.size() > 1 ? " (and " + std::to_string(want.size() - 1) + " more)" : ""));
    }
  }
  return {};
}

}  // namespace mimic::checkpoint
