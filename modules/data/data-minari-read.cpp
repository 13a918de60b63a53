module;
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>
module mimic.data;

import mimic.core;
import :h5;
import :pyjson;

namespace mimic::data {

namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

core::Error bad(core::ErrorCode code, std::string what) { return core::make_error(code, std::move(what)); }

struct Source {
  std::string h5;
  std::string json;  // "" when there is no metadata.json
};

Source locate(const std::string& path) {
  std::error_code ec;
  Source s;
  fs::path dir;
  if (fs::is_directory(path, ec)) {
    dir = fs::exists(fs::path(path) / "data" / "main_data.hdf5", ec) ? fs::path(path) / "data" : fs::path(path);
    s.h5 = (dir / "main_data.hdf5").string();
  } else {
    s.h5 = path;
    dir = fs::path(path).parent_path();
    if (fs::path(path).filename() != "main_data.hdf5") return s;
  }
  const fs::path meta = dir / "metadata.json";
  if (fs::exists(meta, ec)) s.json = meta.string();
  return s;
}

bool json_double(const Json& j, double& out) {
  if (j.is_number()) {
    out = j.get<double>();
    return true;
  }
  return j.is_string() && pyjson::special_value(j.get<std::string>(), out);
}

void flatten_numbers(const Json& j, std::vector<double>& out, bool& ok) {
  double v = 0;
  if (j.is_array()) {
    for (const auto& x : j) flatten_numbers(x, out, ok);
  } else if (json_double(j, v)) {
    out.push_back(v);
  } else {
    ok = false;
  }
}

// Space strings hold JSON inside JSON; only Box bounds are used (action_low / action_high).
void read_action_space(const std::string& text, Metadata& m) {
  const Json space = Json::parse(pyjson::quote_specials(text), nullptr, false);
  if (space.is_discarded() || !space.is_object() || space.value("type", "") != "Box") return;
  std::vector<double> low, high;
  bool ok = true;
  if (space.contains("low")) flatten_numbers(space["low"], low, ok);
  if (space.contains("high")) flatten_numbers(space["high"], high, ok);
  if (ok && low.size() == high.size()) {
    m.action_low = low;
    m.action_high = high;
  }
}

struct Header {
  std::optional<std::int64_t> total_episodes, total_steps, obs_dim, act_dim;
  std::optional<bool> final_observation;
  std::set<std::string> from_json;  // keys metadata.json set; root attributes do not override them
};

// One metadata field, from metadata.json or a root attribute; `text` is the value as text.
void apply_field(const std::string& key, const std::string& text, std::optional<std::int64_t> integer, Metadata& m,
                 Header& h) {
  if (key == "total_episodes")
    h.total_episodes = integer;
  else if (key == "total_steps")
    h.total_steps = integer;
  else if (key == "obs_dim")
    h.obs_dim = integer;
  else if (key == "act_dim")
    h.act_dim = integer;
  else if (key == "mimic_final_observation") {
    if (integer) h.final_observation = *integer != 0;
  } else if (key == "seed") {
    if (integer) m.seed = integer;
  } else if (key == "dataset_id")
    m.dataset_id = text;
  else if (key == "env_name")
    m.env_name = text;
  else if (key == "algorithm_name")
    m.algorithm = text;
  else if (key == "source")
    m.source = text;
  else if (key == "action_space") {
    read_action_space(text, m);
    m.extra[key] = text;
  } else if (key == "env_spec") {
    const Json spec = Json::parse(pyjson::quote_specials(text), nullptr, false);
    if (m.env_name.empty() && !spec.is_discarded() && spec.is_object() && spec.contains("id") && spec["id"].is_string())
      m.env_name = spec["id"].get<std::string>();
    m.extra[key] = text;
  } else if (key == "mimic_env") {
    if (!text.empty()) m.env_name = text;  // mimic's own env name wins over the Gymnasium id of env_spec
    m.extra[key] = text;
  } else
    m.extra[key] = text;
}

core::Expected<void> read_json_metadata(const std::string& path, Metadata& m, Header& h) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const Json j = Json::parse(pyjson::quote_specials(ss.str()), nullptr, false);
  if (!in || j.is_discarded() || !j.is_object())
    return bad(core::ErrorCode::corrupt, "metadata.json is not a JSON object").with_context(path);
  for (const auto& [key, value] : j.items()) {
    std::optional<std::int64_t> integer;
    if (value.is_number_integer()) integer = value.get<std::int64_t>();
    apply_field(key, value.is_string() ? value.get<std::string>() : value.dump(), integer, m, h);
    h.from_json.insert(key);
  }
  return {};
}

void read_root_attributes(h5::Id root, Metadata& m, Header& h, bool fill_only) {
  for (const auto& name : h5::attribute_names(root)) {
    const char cls = h5::attribute_class(root, name);
    std::string text;
    std::optional<std::int64_t> integer;
    if (cls == 's') {
      auto s = h5::read_string_attr(root, name);
      if (!s) continue;
      text = *s;
    } else if (cls == 'i') {
      auto v = h5::read_int_attr(root, name);
      if (!v) continue;
      integer = *v;
      text = std::to_string(*v);
    } else if (cls == 'f') {
      auto v = h5::read_float_attr(root, name);
      if (!v) continue;
      text = pyjson::number(*v);
    } else {
      continue;
    }
    // With a metadata.json (what Minari itself reads), root attributes only add what it did not say.
    if (fill_only && h.from_json.count(name) != 0) continue;
    apply_field(name, text, integer, m, h);
  }
}

std::int64_t trailing(const std::vector<std::int64_t>& shape) {
  std::int64_t d = 1;
  for (std::size_t i = 1; i < shape.size(); ++i) d *= shape[i];
  return d;
}

// Leaf datasets of a (possibly nested) observation group, as "a/b" paths sorted by name.
void list_leaves(h5::Id group, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& child : h5::children(group)) {
    const auto kind = h5::kind_of(group, child);
    if (kind == h5::Kind::dataset) out.push_back(prefix + child);
    if (kind == h5::Kind::group) {
      auto g = h5::open_group(group, child);
      if (g) list_leaves(g->id(), prefix + child + "/", out);
    }
  }
}

core::Expected<h5::Array> read_path(h5::Id group, const std::string& path, std::uint64_t max_el) {
  const auto slash = path.find('/');
  if (slash == std::string::npos) return h5::read_numeric(group, path, false, max_el);
  auto g = h5::open_group(group, path.substr(0, slash));
  if (!g) return g.error();
  return read_path(g->id(), path.substr(slash + 1), max_el);
}

struct ObsBlock {
  std::int64_t rows = 0;
  std::vector<ObsKey> keys;  // empty for a plain dataset
  std::vector<double> values;
  int file_bytes = 8;
};

core::Expected<ObsBlock> read_observations(h5::Id ep, const ReadOptions& opt, std::uint64_t max_el) {
  ObsBlock b;
  const auto kind = h5::kind_of(ep, "observations");
  if (kind == h5::Kind::dataset) {
    auto a = h5::read_numeric(ep, "observations", false, max_el);
    if (!a) return a.error();
    if (a->shape.empty()) return bad(core::ErrorCode::mismatch, "'observations' is a scalar");
    b.rows = a->shape[0];
    b.file_bytes = a->file_bytes;
    b.values = std::move(a->values);
    return b;
  }
  if (kind != h5::Kind::group) return bad(core::ErrorCode::not_found, "missing dataset 'observations'");
  auto g = h5::open_group(ep, "observations");
  if (!g) return g.error();
  std::vector<std::string> leaves;
  list_leaves(g->id(), "", leaves);
  std::sort(leaves.begin(), leaves.end());
  std::vector<std::string> keys = opt.obs_keys.empty() ? leaves : opt.obs_keys;
  std::vector<h5::Array> parts;
  for (const auto& key : keys) {
    if (std::find(leaves.begin(), leaves.end(), key) == leaves.end())
      return bad(core::ErrorCode::not_found, "observation key '" + key + "' not found");
    auto a = read_path(g->id(), key, max_el);
    if (!a) return a.error().with_context("observations");
    if (a->shape.empty()) return bad(core::ErrorCode::mismatch, "'observations/" + key + "' is a scalar");
    if (!parts.empty() && a->shape[0] != b.rows)
      return bad(core::ErrorCode::mismatch, "'observations/" + key + "' has " + std::to_string(a->shape[0]) +
                                                " rows, '" + keys[0] + "' has " + std::to_string(b.rows));
    b.rows = a->shape[0];
    b.file_bytes = a->file_bytes;
    b.keys.push_back({key, trailing(a->shape)});
    parts.push_back(std::move(*a));
  }
  std::int64_t dim = 0;
  for (const auto& k : b.keys) dim += k.dim;
  b.values.resize(static_cast<std::size_t>(b.rows * dim));
  std::int64_t col = 0;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const std::int64_t d = b.keys[p].dim;
    for (std::int64_t r = 0; r < b.rows; ++r)
      std::copy_n(parts[p].values.begin() + r * d, d, b.values.begin() + r * dim + col);
    col += d;
  }
  return b;
}

core::Expected<std::vector<std::uint8_t>> read_flag_column(h5::Id loc, const std::string& name, std::int64_t rows,
                                                           std::int64_t alt_rows, std::uint64_t max_el) {
  auto f = h5::read_flags(loc, name, max_el);
  if (!f) return f.error();
  const std::int64_t got = f->shape.empty() ? 0 : f->shape[0];
  if (f->shape.empty() || (got != rows && got != alt_rows) || trailing(f->shape) != 1)
    return bad(core::ErrorCode::mismatch,
               "'" + name + "' has " + std::to_string(got) + " rows, expected " + std::to_string(rows));
  return std::move(f->values);
}

const std::set<std::string> kStatAttrs = {"id",           "total_steps", "seed",        "rewards_sum",
                                          "rewards_mean", "rewards_std", "rewards_max", "rewards_min"};

core::Expected<void> read_episode(h5::Id root, std::int64_t k, const ReadOptions& opt, std::optional<bool>& final_obs,
                                  Dataset& ds, std::uint64_t max_el) {
  const std::string name = "episode_" + std::to_string(k);
  auto g = h5::open_group(root, name);
  if (!g) return g.error();
  const h5::Id ep = g->id();
  Episode e;
  e.id = k;
  auto rewards = h5::read_numeric(ep, "rewards", false, max_el);
  if (!rewards) return rewards.error().with_context(name);
  if (rewards->shape.empty() || trailing(rewards->shape) != 1)
    return bad(core::ErrorCode::mismatch, "'rewards' must be (N,) or (N, 1)").with_context(name);
  const std::int64_t n = rewards->shape[0];
  e.rewards = std::move(rewards->values);
  auto obs = read_observations(ep, opt, max_el);
  if (!obs) return obs.error().with_context(name);
  const std::int64_t obs_dim = obs->rows > 0 ? static_cast<std::int64_t>(obs->values.size()) / obs->rows
                                             : (obs->keys.empty() ? ds.meta.obs_dim : 0);
  if (!final_obs) final_obs = obs->rows == n + 1;
  const std::int64_t want_rows = *final_obs ? n + 1 : n;
  if (obs->rows != want_rows)
    return bad(core::ErrorCode::mismatch, "'observations' has " + std::to_string(obs->rows) + " rows for " +
                                              std::to_string(n) + " steps, expected " + std::to_string(want_rows))
        .with_context(name);
  auto act = h5::kind_of(ep, "actions") == h5::Kind::group
                 ? core::Expected<h5::Array>(bad(core::ErrorCode::unsupported, "dict action spaces are not supported"))
                 : h5::read_numeric(ep, "actions", false, max_el);
  if (!act) return act.error().with_context(name);
  if (act->shape.empty() || act->shape[0] != n)
    return bad(core::ErrorCode::mismatch, "'actions' has " + std::to_string(act->shape.empty() ? 0 : act->shape[0]) +
                                              " rows, 'rewards' has " + std::to_string(n))
        .with_context(name);
  auto terms = read_flag_column(ep, "terminations", n, n, max_el);
  if (!terms) return terms.error().with_context(name);
  auto truncs = read_flag_column(ep, "truncations", n, n, max_el);
  if (!truncs) return truncs.error().with_context(name);
  e.terminations = std::move(*terms);
  e.truncations = std::move(*truncs);
  e.observations = std::move(obs->values);
  e.actions = std::move(act->values);
  if (h5::kind_of(ep, "infos") == h5::Kind::group) {
    auto infos = h5::open_group(ep, "infos");
    if (!infos) return infos.error().with_context(name);
    for (const auto& key : h5::children(infos->id())) {
      if (h5::kind_of(infos->id(), key) != h5::Kind::dataset) continue;
      if (key == "success") {
        auto s = read_flag_column(infos->id(), key, n + 1, n, max_el);
        if (!s) return s.error().with_context("infos").with_context(name);
        e.success = std::move(*s);
        continue;
      }
      auto a = h5::read_numeric(infos->id(), key, true, max_el);
      if (!a || a->shape.empty() || a->shape.size() > 2) continue;  // non-numeric infos are not kept
      InfoColumn c;
      c.rows = a->shape[0];
      c.dim = trailing(a->shape);
      c.flat = a->shape.size() == 1;
      c.dtype = a->file_bytes == 4 && a->is_float ? Scalar::f32 : Scalar::f64;
      c.values = std::move(a->values);
      e.infos.emplace(key, std::move(c));
    }
  }
  for (const auto& attr : h5::attribute_names(ep)) {
    const char cls = h5::attribute_class(ep, attr);
    if (attr == "total_steps" && cls == 'i') {
      const auto v = h5::read_int_attr(ep, attr);
      if (v && *v != n)
        return bad(core::ErrorCode::mismatch, "attribute total_steps = " + std::to_string(*v) +
                                                  " but the arrays hold " + std::to_string(n) + " steps")
            .with_context(name);
    } else if (attr == "seed" && cls == 'i') {
      if (auto v = h5::read_int_attr(ep, attr)) e.seed = *v;
    } else if (cls == 's' && kStatAttrs.count(attr) == 0) {
      if (auto v = h5::read_string_attr(ep, attr)) e.labels[attr] = *v;
    }
  }
  // The first episode fixes the layout; later ones must agree.
  if (ds.episodes.empty()) {
    ds.meta.obs_dim = obs_dim;
    ds.meta.obs_keys = obs->keys;
    ds.meta.act_dim = trailing(act->shape);
    ds.meta.obs_dtype = obs->file_bytes == 4 ? Scalar::f32 : Scalar::f64;
    ds.meta.action_dtype = act->file_bytes == 4 ? Scalar::f32 : Scalar::f64;
  } else if (obs_dim != ds.meta.obs_dim || trailing(act->shape) != ds.meta.act_dim) {
    return bad(core::ErrorCode::mismatch, "obs_dim " + std::to_string(obs_dim) + " / act_dim " +
                                              std::to_string(trailing(act->shape)) + " differ from episode_0's " +
                                              std::to_string(ds.meta.obs_dim) + " / " + std::to_string(ds.meta.act_dim))
        .with_context(name);
  }
  ds.episodes.push_back(std::move(e));
  return {};
}

core::Expected<Dataset> read_minari_file(const Source& src, const ReadOptions& opt) {
  Dataset ds;
  Header h;
  if (!src.json.empty()) {
    auto ok = read_json_metadata(src.json, ds.meta, h);
    if (!ok) return ok.error();
  }
  auto file = h5::open_read(src.h5);
  if (!file) return file.error();
  const h5::Id root = file->id();
  read_root_attributes(root, ds.meta, h, !src.json.empty());
  std::error_code ec;
  const std::uint64_t max_el = (fs::file_size(src.h5, ec) + (1u << 20)) * 1100;
  std::vector<std::int64_t> ids;
  if (h.total_episodes) {
    if (*h.total_episodes < 0) return bad(core::ErrorCode::corrupt, "negative total_episodes");
    for (std::int64_t k = 0; k < *h.total_episodes; ++k) ids.push_back(k);
  } else {
    for (const auto& child : h5::children(root)) {
      if (child.rfind("episode_", 0) != 0 || child.size() == 8 || child.size() > 26) continue;
      if (child.find_first_not_of("0123456789", 8) != std::string::npos) continue;
      ids.push_back(std::stoll(child.substr(8)));
    }
    std::sort(ids.begin(), ids.end());  // numeric, not lexical: episode_10 after episode_9
    if (ids.empty()) return bad(core::ErrorCode::corrupt, "no episode_<n> groups at the root");
  }
  if (opt.max_episodes >= 0 && static_cast<std::int64_t>(ids.size()) > opt.max_episodes)
    ids.resize(static_cast<std::size_t>(opt.max_episodes));
  std::optional<bool> final_obs = h.final_observation;
  for (std::int64_t k : ids) {
    auto ok = read_episode(root, k, opt, final_obs, ds, max_el);
    if (!ok) return ok.error();
  }
  ds.final_observation = final_obs.value_or(true);
  if (h.total_steps && opt.max_episodes < 0 && *h.total_steps != total_steps(ds))
    return bad(core::ErrorCode::mismatch, "metadata total_steps = " + std::to_string(*h.total_steps) +
                                              " but the episodes hold " + std::to_string(total_steps(ds)));
  // A key selection legitimately narrows obs_dim below the stored one.
  if ((h.obs_dim && opt.obs_keys.empty() && *h.obs_dim != ds.meta.obs_dim) ||
      (h.act_dim && *h.act_dim != ds.meta.act_dim))
    return bad(core::ErrorCode::mismatch, "root attributes obs_dim/act_dim disagree with the episode arrays");
  if (!ds.meta.action_low.empty() && static_cast<std::int64_t>(ds.meta.action_low.size()) != ds.meta.act_dim) {
    ds.meta.action_low.clear();
    ds.meta.action_high.clear();
  }
  if (ds.meta.source.empty()) ds.meta.source = "minari";
  auto ok = validate(ds);
  if (!ok) return ok.error();
  return ds;
}

}  // namespace

core::Expected<Dataset> read_minari(const std::string& path, const ReadOptions& options) {
  const Source src = locate(path);
  auto ds = read_minari_file(src, options);
  if (!ds) return ds.error().with_context("dataset " + path);
  return ds;
}

}  // namespace mimic::data
