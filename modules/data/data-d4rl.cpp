module;
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>
module mimic.data;

import mimic.core;
import :h5;

namespace mimic::data {

namespace {

core::Error bad(core::ErrorCode code, std::string what) { return core::make_error(code, std::move(what)); }

struct Flat {
  std::vector<double> values;
  std::int64_t rows = 0, dim = 1;
  bool is_float = true;
  int file_bytes = 8;
};

core::Expected<Flat> read_flat(h5::Id loc, const std::string& name, std::int64_t rows, bool vector_only,
                               std::uint64_t max_el) {
  auto a = h5::read_numeric(loc, name, false, max_el);
  if (!a) return a.error();
  Flat f;
  f.rows = a->shape.empty() ? 0 : a->shape[0];
  for (std::size_t i = 1; i < a->shape.size(); ++i) f.dim *= a->shape[i];
  if (a->shape.empty() || a->shape.size() > 2 || (rows >= 0 && f.rows != rows) || (vector_only && f.dim != 1))
    return bad(core::ErrorCode::mismatch, "'" + name + "' has " + std::to_string(f.rows) + " rows of " +
                                              std::to_string(f.dim) + ", expected " +
                                              (rows >= 0 ? std::to_string(rows) : std::string("N")) +
                                              (vector_only ? " rows, shape (N,) or (N, 1)" : " rows"));
  f.values = std::move(a->values);
  f.file_bytes = a->file_bytes;
  return f;
}

core::Expected<std::vector<std::uint8_t>> read_bools(h5::Id loc, const std::string& name, std::int64_t rows,
                                                     std::uint64_t max_el) {
  auto f = h5::read_flags(loc, name, max_el);
  if (!f) return f.error();
  std::int64_t dim = 1;
  for (std::size_t i = 1; i < f->shape.size(); ++i) dim *= f->shape[i];
  if (f->shape.empty() || f->shape[0] != rows || dim != 1)
    return bad(core::ErrorCode::mismatch, "'" + name + "' has " + std::to_string(f->shape.empty() ? 0 : f->shape[0]) +
                                              " rows, expected " + std::to_string(rows) + ", shape (N,) or (N, 1)");
  return std::move(f->values);
}

void append_rows(std::vector<double>& out, const std::vector<double>& in, std::int64_t dim, std::int64_t from,
                 std::int64_t to) {
  out.insert(out.end(), in.begin() + from * dim, in.begin() + to * dim);
}

void append_rows(std::vector<std::uint8_t>& out, const std::vector<std::uint8_t>& in, std::int64_t from,
                 std::int64_t to) {
  out.insert(out.end(), in.begin() + from, in.begin() + to);
}

core::Expected<Dataset> read_d4rl_file(const std::string& path) {
  auto file = h5::open_read(path);
  if (!file) return file.error();
  const h5::Id root = file->id();
  std::error_code ec;
  const std::uint64_t max_el = (std::filesystem::file_size(path, ec) + (1u << 20)) * 1100;
  auto obs = read_flat(root, "observations", -1, false, max_el);
  if (!obs) return obs.error();
  const std::int64_t n = obs->rows;
  auto act = read_flat(root, "actions", n, false, max_el);
  if (!act) return act.error();
  auto rew = read_flat(root, "rewards", n, true, max_el);
  if (!rew) return rew.error();
  auto terminals = read_bools(root, "terminals", n, max_el);
  if (!terminals) return terminals.error();
  std::vector<std::uint8_t> ends;
  if (h5::kind_of(root, "timeouts") == h5::Kind::dataset) {
    auto t = read_bools(root, "timeouts", n, max_el);
    if (!t) return t.error();
    ends = std::move(*t);
  } else {
    ends = *terminals;
  }
  std::vector<std::pair<std::string, Flat>> infos;
  if (h5::kind_of(root, "infos") == h5::Kind::group) {
    auto g = h5::open_group(root, "infos");
    if (!g) return g.error();
    for (const auto& key : h5::children(g->id())) {
      if (h5::kind_of(g->id(), key) != h5::Kind::dataset) continue;
      auto f = read_flat(g->id(), key, n, false, max_el);
      if (!f) return f.error().with_context("infos");
      infos.emplace_back(key, std::move(*f));
    }
  }
  Dataset ds;
  ds.meta.source = "d4rl";
  ds.meta.obs_dim = obs->dim;
  ds.meta.act_dim = act->dim;
  ds.meta.obs_dtype = obs->file_bytes == 4 ? Scalar::f32 : Scalar::f64;
  ds.meta.action_dtype = act->file_bytes == 4 ? Scalar::f32 : Scalar::f64;
  std::int64_t start = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    if (!ends[static_cast<std::size_t>(i)] && i != n - 1) continue;
    // Records [start, i]: transitions start..i-1, observations start..i.
    const std::int64_t steps = i - start;
    if (steps > 0) {
      Episode e;
      e.id = static_cast<std::int64_t>(ds.episodes.size());
      append_rows(e.observations, obs->values, obs->dim, start, i + 1);
      append_rows(e.actions, act->values, act->dim, start, i);
      append_rows(e.rewards, rew->values, 1, start, i);
      append_rows(e.terminations, *terminals, start, i);
      e.truncations.assign(static_cast<std::size_t>(steps), 0);
      e.truncations.back() = 1;
      for (const auto& [key, f] : infos) {
        InfoColumn c;
        c.rows = steps + 1;
        c.dim = f.dim;
        c.dtype = f.file_bytes == 4 ? Scalar::f32 : Scalar::f64;
        append_rows(c.values, f.values, f.dim, start, i + 1);
        e.infos.emplace(key, std::move(c));
      }
      ds.episodes.push_back(std::move(e));
    }
    start = i + 1;
  }
  if (auto ok = validate(ds); !ok) return ok.error();
  return ds;
}

}  // namespace

core::Expected<Dataset> read_d4rl(const std::string& path) {
  auto ds = read_d4rl_file(path);
  if (!ds) return ds.error().with_context("dataset " + path);
  return ds;
}

void d4rl_to_gymnasium_frame(Dataset& ds, std::int64_t map_rows, std::int64_t map_cols) {
  core::check(ds.meta.obs_dim == 4, "d4rl_to_gymnasium_frame: obs_dim must be 4 ([p, q, vp, vq])");
  const double h = static_cast<double>(map_rows), w = static_cast<double>(map_cols);
  auto position = [&](double* p) {
    const double row = p[0], col = p[1];
    p[0] = col + 0.7 - w / 2.0;
    p[1] = h / 2.0 - 0.7 - row;
  };
  auto velocity = [](double* v) {
    const double vr = v[0], vc = v[1];
    v[0] = vc;
    v[1] = -vr;
  };
  for (auto& e : ds.episodes) {
    for (std::size_t r = 0; r + 4 <= e.observations.size(); r += 4) {
      position(&e.observations[r]);
      velocity(&e.observations[r + 2]);
    }
    for (auto& [key, c] : e.infos) {
      if (c.dim != 2) continue;
      for (std::size_t r = 0; r + 2 <= c.values.size(); r += 2) {
        if (key == "qpos" || key == "goal")
          position(&c.values[r]);
        else if (key == "qvel")
          velocity(&c.values[r]);
      }
    }
  }
}

}  // namespace mimic::data
