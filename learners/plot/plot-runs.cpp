module;
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>
module mimic.learners.plot;
import mimic.core;

namespace mimic::learners::plot {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::optional<std::string> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The legend name of a run folder: its last component, or the last two for sweep cells
// (".../expert_episodes=5/seed-2"), whose last component alone says only the seed.
std::string folder_name(const std::string& dir) {
  std::filesystem::path p(dir);
  while (!p.empty() && p.filename().empty()) p = p.parent_path();  // "runs/a/" → "runs/a"
  const auto name = p.filename().string();
  if (name.empty() || name == ".") return dir;
  const auto parent = p.parent_path().filename().string();
  if (name.rfind("seed-", 0) == 0 && !parent.empty() && parent != ".") return parent + "/" + name;
  return name;
}

std::string json_text(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) return {};
  const auto& v = j[key];
  return v.is_string() ? v.get<std::string>() : v.dump();
}

double json_number(const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) return kNaN;
  const auto& v = j[key];
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return std::strtod(v.get<std::string>().c_str(), nullptr);
  return kNaN;
}

std::string subtitle(const RunInfo& r) {
  std::string s;
  for (const auto* part : {&r.env, &r.algo, &r.policy}) {
    if (part->empty()) continue;
    if (!s.empty()) s += " · ";
    s += *part;
  }
  return s;
}

}  // namespace

core::Expected<RunInfo> read_run(const std::string& dir) {
  RunInfo r;
  r.dir = dir;
  r.name = folder_name(dir);
  if (!std::filesystem::is_directory(dir)) {
    return core::make_error(core::ErrorCode::not_found, "run " + dir + ": no such folder");
  }
  auto m = read_metrics_csv((std::filesystem::path(dir) / "metrics.csv").string());
  if (!m) return m.error().with_context("run " + dir);
  r.metrics = std::move(*m);
  if (auto text = slurp((std::filesystem::path(dir) / "config.json").string())) {
    const auto j = nlohmann::json::parse(*text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      return core::make_error(core::ErrorCode::corrupt, "run " + dir + ": config.json is not a JSON object");
    }
    r.env = json_text(j, "env");
    r.algo = json_text(j, "algo");
    r.policy = json_text(j, "policy");
    if (j.contains("config") && j["config"].is_object()) {
      const double e = json_number(j["config"], "eval_every_episodes");
      if (std::isfinite(e)) r.periodic_episodes = static_cast<int>(e);
    }
  }
  if (auto text = slurp((std::filesystem::path(dir) / "eval.json").string())) {
    const auto j = nlohmann::json::parse(*text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("success_rate")) {
      return core::make_error(core::ErrorCode::corrupt, "run " + dir + ": eval.json has no success_rate");
    }
    FinalEval f;
    f.success_rate = json_number(j, "success_rate");
    f.wilson_low = json_number(j, "wilson_low");
    f.wilson_high = json_number(j, "wilson_high");
    f.avg_reward_success = json_number(j, "avg_reward_success");
    f.avg_reward_all = json_number(j, "avg_reward_all");
    const double eps = json_number(j, "episodes");
    f.episodes = std::isfinite(eps) ? static_cast<int>(eps) : 0;
    r.final_eval = f;
  } else if (r.metrics.final_eval && std::isfinite(r.metrics.final_eval->eval_success)) {
    // eval.json missing (older run): the final row still has the rate, just no interval.
    FinalEval f;
    f.success_rate = r.metrics.final_eval->eval_success;
    f.wilson_low = f.wilson_high = kNaN;
    f.avg_reward_all = r.metrics.final_eval->eval_reward;
    r.final_eval = f;
  }
  return r;
}

Chart loss_chart(std::span<const RunInfo> runs) {
  Chart c;
  c.title = runs.size() == 1 ? "training loss: " + runs[0].name : "training loss";
  c.x_label = "optimiser step";
  c.y_label = "mean loss per epoch / round / iteration";
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  bool all_positive = true;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    Series s;
    s.label = runs.size() == 1 ? "" : runs[i].name;
    s.color = static_cast<int>(i);
    for (const auto& row : runs[i].metrics.rows) {
      s.x.push_back(static_cast<double>(row.step));
      s.y.push_back(row.loss);
      if (std::isfinite(row.loss)) {
        all_positive = all_positive && row.loss > 0;
        lo = std::min(lo, row.loss);
        hi = std::max(hi, row.loss);
      }
    }
    // A handful of epochs reads better with a dot on each.
    if (s.x.size() <= 40) s.marker = Marker::circle;
    c.series.push_back(std::move(s));
  }
  c.y_log = all_positive && lo > 0 && hi / lo > 100;
  if (runs.size() == 1) c.note = subtitle(runs[0]);
  return c;
}

Chart success_chart(std::span<const RunInfo> runs) {
  Chart c;
  c.title = runs.size() == 1 ? "success rate: " + runs[0].name : "success rate";
  c.x_label = "optimiser step";
  c.y_label = "success rate";
  c.y_min = -0.02;
  c.y_max = 1.04;
  bool any_periodic = false;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunInfo& r = runs[i];
    Series p;
    p.color = static_cast<int>(i);
    p.marker = Marker::circle;
    for (const auto& row : r.metrics.rows) {
      if (!std::isfinite(row.eval_success)) continue;
      p.x.push_back(static_cast<double>(row.step));
      p.y.push_back(row.eval_success);
    }
    if (!p.x.empty()) {
      any_periodic = true;
      const std::string eps = r.periodic_episodes > 0 ? " (" + std::to_string(r.periodic_episodes) + " episodes)" : "";
      p.label = runs.size() == 1 ? "periodic evaluation" + eps : r.name + ": periodic" + eps;
      c.series.push_back(std::move(p));
    }
    if (r.final_eval) {
      Series f;
      // Alone, the final point stands out in red; in an overlay it keeps its run's colour.
      f.color = runs.size() == 1 ? 3 : static_cast<int>(i);
      f.line = false;
      f.marker = Marker::diamond;
      f.x = {static_cast<double>(r.metrics.last_step())};
      f.y = {r.final_eval->success_rate};
      f.y_low = {r.final_eval->wilson_low};
      f.y_high = {r.final_eval->wilson_high};
      const std::string eps = r.final_eval->episodes > 0 ? std::to_string(r.final_eval->episodes) + " episodes, " : "";
      const std::string rate = short_number(std::round(r.final_eval->success_rate * 1000) / 1000);
      f.label = (runs.size() == 1 ? std::string("final evaluation ") : r.name + ": final ") + rate + " (" + eps +
                "95 % Wilson)";
      c.series.push_back(std::move(f));
    }
  }
  std::string note = runs.size() == 1 ? subtitle(runs[0]) : "";
  if (!any_periodic)
    note += std::string(note.empty() ? "" : "; ") + "no periodic evaluation (set eval_every to add one)";
  c.note = note;
  return c;
}

core::Expected<void> write_run_plots(const std::string& run_dir) {
  auto run = read_run(run_dir);
  if (!run) return run.error();
  const std::span<const RunInfo> one(&*run, 1);
  Figure loss;
  loss.panels.push_back(loss_chart(one));
  if (auto ok = write_png((std::filesystem::path(run_dir) / "loss.png").string(), loss); !ok) return ok;
  Figure success;
  success.panels.push_back(success_chart(one));
  return write_png((std::filesystem::path(run_dir) / "success.png").string(), success);
}

core::Expected<void> write_overlay_plot(std::span<const std::string> run_dirs, const std::string& out_png,
                                        const std::string& caption) {
  if (run_dirs.empty()) return core::make_error(core::ErrorCode::invalid_argument, "plot: no run folders given");
  std::vector<RunInfo> runs;
  for (const auto& d : run_dirs) {
    auto r = read_run(d);
    if (!r) return r.error();
    runs.push_back(std::move(*r));
  }
  // Equal legend names (runs/a/x and runs/b/x) fall back to the folders as given.
  for (std::size_t i = 0; i < runs.size(); ++i) {
    for (std::size_t j = 0; j < runs.size(); ++j) {
      if (i != j && runs[i].name == runs[j].name) {
        runs[i].name = runs[i].dir;
        break;
      }
    }
  }
  Figure f;
  f.panels.push_back(loss_chart(runs));
  f.panels.push_back(success_chart(runs));
  f.caption = caption;
  return write_png(out_png, f);
}

}  // namespace mimic::learners::plot
