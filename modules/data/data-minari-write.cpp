module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <string>
#include <vector>
module mimic.data;

import mimic.checkpoint;
import mimic.core;
import :h5;
import :pyjson;

namespace mimic::data {

namespace {

namespace fs = std::filesystem;

// The Minari release whose layout is written; every Minari 0.5.x lists it as supported.
constexpr const char* kMinariVersion = "0.5.0";

// Root attribute names the writer owns; extra entries with these names are not copied.
const std::set<std::string> kReserved = {
    "total_episodes", "total_steps", "dataset_id", "env_name",          "algorithm_name", "source",
    "obs_dim",        "act_dim",     "seed",       "observation_space", "action_space",   "mimic_final_observation"};

std::string dtype_name(Scalar s) { return s == Scalar::f32 ? "float32" : "float64"; }

std::string box(Scalar dtype, std::int64_t dim, const std::vector<double>& low, const std::vector<double>& high) {
  std::string s =
      R"({"type": "Box", "dtype": ")" + dtype_name(dtype) + R"(", "shape": [)" + std::to_string(dim) + R"(], "low": [)";
  for (std::int64_t i = 0; i < dim; ++i)
    s += (i ? ", " : "") + pyjson::number(low.empty() ? -INFINITY : low[static_cast<std::size_t>(i)]);
  s += R"(], "high": [)";
  for (std::int64_t i = 0; i < dim; ++i)
    s += (i ? ", " : "") + pyjson::number(high.empty() ? INFINITY : high[static_cast<std::size_t>(i)]);
  return s + "]}";
}

std::string observation_space(const Metadata& m) {
  if (m.obs_keys.empty()) return box(m.obs_dtype, m.obs_dim, {}, {});
  // Minari's Dict serialisation: {"type": "Dict", "subspaces": {name: space}}; nested keys
  // ("a/b") become nested Dicts.
  nlohmann::ordered_json tree = nlohmann::ordered_json::object();
  for (const auto& k : m.obs_keys) {
    auto* node = &tree;
    std::string rest = k.name;
    for (auto slash = rest.find('/'); slash != std::string::npos; slash = rest.find('/')) {
      node = &(*node)[rest.substr(0, slash)];
      rest = rest.substr(slash + 1);
    }
    (*node)[rest] = k.dim;
  }
  auto render = [&](auto&& self, const nlohmann::ordered_json& t) -> std::string {
    std::string s = R"({"type": "Dict", "subspaces": {)";
    bool first = true;
    for (const auto& [name, v] : t.items()) {
      s += (first ? "" : ", ") + nlohmann::json(name).dump() + ": " +
           (v.is_object() ? self(self, v) : box(m.obs_dtype, v.get<std::int64_t>(), {}, {}));
      first = false;
    }
    return s + "}}";
  };
  return render(render, tree);
}

std::string action_space(const Metadata& m) { return box(m.action_dtype, m.act_dim, m.action_low, m.action_high); }

// Minari's id form, (namespace/)name-vN with no ':' (an algorithm such as "expert:course" goes
// into algorithm_name, not the id).
std::string default_id(const Metadata& m) {
  if (!m.dataset_id.empty()) return m.dataset_id;
  std::string algo = m.algorithm.empty() ? std::string("expert") : m.algorithm.substr(0, m.algorithm.find(':'));
  return "mimic/" + (m.env_name.empty() ? std::string("unknown") : m.env_name) + "/" + algo + "-v0";
}

int bytes_of(Scalar s) { return s == Scalar::f32 ? 4 : 8; }

core::Expected<void> write_episode(h5::Id root, std::int64_t k, const Episode& e, const Dataset& ds) {
  const std::string name = "episode_" + std::to_string(k);
  auto g = h5::create_group(root, name);
  if (!g) return g.error();
  const h5::Id ep = g->id();
  const auto& m = ds.meta;
  const std::int64_t n = e.n_steps();
  const std::int64_t rows = ds.final_observation ? n + 1 : n;
  if (m.obs_keys.empty()) {
    auto ok = h5::write_numeric(ep, "observations", {rows, m.obs_dim}, e.observations.data(), bytes_of(m.obs_dtype));
    if (!ok) return ok;
  } else {
    auto og = h5::create_group(ep, "observations");
    if (!og) return og.error();
    std::int64_t col = 0;
    for (const auto& key : m.obs_keys) {
      std::vector<double> part(static_cast<std::size_t>(rows * key.dim));
      for (std::int64_t r = 0; r < rows; ++r)
        for (std::int64_t c = 0; c < key.dim; ++c)
          part[static_cast<std::size_t>(r * key.dim + c)] =
              e.observations[static_cast<std::size_t>(r * m.obs_dim + col + c)];
      col += key.dim;
      // Nested keys "a/b" live in subgroups, as Minari stores nested Dict spaces.
      std::vector<h5::Handle> chain;
      h5::Id parent = og->id();
      std::string rest = key.name;
      for (auto slash = rest.find('/'); slash != std::string::npos; slash = rest.find('/')) {
        const std::string sub = rest.substr(0, slash);
        auto next =
            h5::kind_of(parent, sub) == h5::Kind::group ? h5::open_group(parent, sub) : h5::create_group(parent, sub);
        if (!next) return next.error();
        chain.push_back(std::move(*next));
        parent = chain.back().id();
        rest = rest.substr(slash + 1);
      }
      auto ok = h5::write_numeric(parent, rest, {rows, key.dim}, part.data(), bytes_of(m.obs_dtype));
      if (!ok) return ok;
    }
  }
  for (auto ok :
       {h5::write_numeric(ep, "actions", {n, m.act_dim}, e.actions.data(), bytes_of(m.action_dtype)),
        h5::write_numeric(ep, "rewards", {n}, e.rewards.data(), 8), h5::write_flags(ep, "terminations", e.terminations),
        h5::write_flags(ep, "truncations", e.truncations)})
    if (!ok) return ok;
  if (!e.success.empty() || !e.infos.empty()) {
    auto ig = h5::create_group(ep, "infos");
    if (!ig) return ig.error();
    if (!e.success.empty())
      if (auto ok = h5::write_flags(ig->id(), "success", e.success); !ok) return ok;
    for (const auto& [key, c] : e.infos) {
      const std::vector<std::int64_t> shape =
          c.flat ? std::vector<std::int64_t>{c.rows} : std::vector<std::int64_t>{c.rows, c.dim};
      if (auto ok = h5::write_numeric(ig->id(), key, shape, c.values.data(), bytes_of(c.dtype)); !ok) return ok;
    }
  }
  if (auto ok = h5::write_int_attr(ep, "id", k); !ok) return ok;
  if (auto ok = h5::write_int_attr(ep, "total_steps", n); !ok) return ok;
  if (e.seed)
    if (auto ok = h5::write_int_attr(ep, "seed", *e.seed); !ok) return ok;
  if (n > 0) {
    // The statistics Minari stores per episode (NumPy's sum/mean/std with ddof 0/max/min).
    double sum = 0, mx = e.rewards[0], mn = e.rewards[0];
    for (double r : e.rewards) sum += r, mx = std::max(mx, r), mn = std::min(mn, r);
    const double mean = sum / static_cast<double>(n);
    double var = 0;
    for (double r : e.rewards) var += (r - mean) * (r - mean);
    const double stats[5] = {sum, mean, std::sqrt(var / static_cast<double>(n)), mx, mn};
    const char* names[5] = {"rewards_sum", "rewards_mean", "rewards_std", "rewards_max", "rewards_min"};
    for (int i = 0; i < 5; ++i)
      if (auto ok = h5::write_float_attr(ep, names[i], stats[i]); !ok) return ok;
  }
  for (const auto& [key, value] : e.labels)
    if (auto ok = h5::write_string_attr(ep, key, value); !ok) return ok;
  return {};
}

core::Expected<void> write_file(const std::string& temp, const Dataset& ds) {
  auto file = h5::create_file(temp);
  if (!file) return file.error();
  const h5::Id root = file->id();
  const auto& m = ds.meta;
  for (auto ok :
       {h5::write_int_attr(root, "total_episodes", static_cast<std::int64_t>(ds.episodes.size())),
        h5::write_int_attr(root, "total_steps", total_steps(ds)),
        h5::write_string_attr(root, "dataset_id", default_id(m)), h5::write_string_attr(root, "env_name", m.env_name),
        h5::write_string_attr(root, "algorithm_name", m.algorithm), h5::write_string_attr(root, "source", m.source),
        h5::write_int_attr(root, "obs_dim", m.obs_dim), h5::write_int_attr(root, "act_dim", m.act_dim),
        h5::write_string_attr(root, "observation_space", observation_space(m)),
        h5::write_string_attr(root, "action_space", action_space(m)),
        h5::write_int_attr(root, "mimic_final_observation", ds.final_observation ? 1 : 0)})
    if (!ok) return ok;
  if (m.seed)
    if (auto ok = h5::write_int_attr(root, "seed", *m.seed); !ok) return ok;
  for (const auto& [key, value] : m.extra)
    if (kReserved.count(key) == 0)
      if (auto ok = h5::write_string_attr(root, key, value); !ok) return ok;
  for (std::size_t k = 0; k < ds.episodes.size(); ++k)
    if (auto ok = write_episode(root, static_cast<std::int64_t>(k), ds.episodes[k], ds); !ok)
      return ok.error().with_context("episode " + std::to_string(k));
  return {};
}

}  // namespace

core::Expected<void> write_minari_hdf5(const std::string& path, const Dataset& dataset) {
  if (auto ok = validate(dataset); !ok) return ok.error().with_context("dataset " + path);
  const std::string temp = checkpoint::temp_path_for(path);
  auto ok = write_file(temp, dataset);  // the HDF5 file is closed when write_file returns
  if (!ok) {
    checkpoint::discard_temp_file(temp);
    return ok.error().with_context("dataset " + path);
  }
  if (auto done = checkpoint::commit_temp_file(temp, path); !done) return done.error().with_context("dataset " + path);
  return {};
}

std::string minari_metadata_json(const Dataset& ds, std::uint64_t hdf5_bytes) {
  const auto& m = ds.meta;
  auto extra = [&](const char* key, const std::string& fallback) {
    auto it = m.extra.find(key);
    return it != m.extra.end() ? it->second : fallback;
  };
  nlohmann::ordered_json j;
  j["dataset_id"] = default_id(m);
  j["total_episodes"] = ds.episodes.size();
  j["total_steps"] = total_steps(ds);
  j["data_format"] = "hdf5";
  j["observation_space"] = observation_space(m);
  j["action_space"] = action_space(m);
  // JSON strings containing JSON, as Minari stores EnvSpec.to_json(). Without a spec (a dataset
  // not made by `mimic collect`) the env is only named: no entry point, so Minari takes the
  // spaces above and recover_environment() says it cannot make the env.
  std::string spec = m.env_spec;
  if (spec.empty() && !m.env_name.empty()) {
    spec = nlohmann::ordered_json{{"id", m.env_name},
                                  {"entry_point", nullptr},
                                  {"reward_threshold", nullptr},
                                  {"nondeterministic", false},
                                  {"max_episode_steps", nullptr},
                                  {"disable_env_checker", false},
                                  {"kwargs", nlohmann::json::object()},
                                  {"additional_wrappers", nlohmann::json::array()},
                                  {"vector_entry_point", nullptr}}
               .dump();
  }
  if (!spec.empty()) {
    j["env_spec"] = spec;
    j["eval_env_spec"] = m.eval_env_spec.empty() ? spec : m.eval_env_spec;
  }
  j["jpeg_encoding"] = false;
  j["minari_version"] = kMinariVersion;
  j["author"] = nlohmann::json::array({extra("author", "mimic")});
  j["author_email"] = nlohmann::json::array();
  j["algorithm_name"] = m.algorithm;
  j["code_permalink"] = extra("code_permalink", "");
  j["description"] = extra("description", "mimic demonstration dataset (source: " + m.source + ")");
  j["requirements"] = m.requirements;
  j["dataset_size"] = std::round(static_cast<double>(hdf5_bytes) / 1e6 * 10.0) / 10.0;
  j["mimic_env"] = m.env_name;
  j["mimic_source"] = m.source;
  for (const char* key : {"expert_mode", "expert_noise_sigma"}) {
    if (auto it = m.extra.find(key); it != m.extra.end()) j[std::string("mimic_") + key] = it->second;
  }
  return j.dump(1);
}

core::Expected<void> write_minari_dir(const std::string& dir, const Dataset& dataset) {
  const std::string where = "dataset " + dir;
  if (!dataset.final_observation)
    return core::make_error(core::ErrorCode::unsupported,
                            "Minari needs n_steps + 1 observations per episode; this dataset has no final observations")
        .with_context(where);
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "data", ec);
  if (ec) return core::make_error(core::ErrorCode::io, "cannot create " + dir + "/data: " + ec.message());
  const std::string h5_path = (fs::path(dir) / "data" / "main_data.hdf5").string();
  if (auto ok = write_minari_hdf5(h5_path, dataset); !ok) return ok;
  const std::string text = minari_metadata_json(dataset, fs::file_size(h5_path, ec));
  const auto bytes = std::as_bytes(std::span(text.data(), text.size()));
  if (auto ok = checkpoint::write_file_atomic((fs::path(dir) / "data" / "metadata.json").string(), bytes); !ok)
    return ok.error().with_context(where);
  return {};
}

}  // namespace mimic::data
