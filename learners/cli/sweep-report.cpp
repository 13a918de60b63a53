// `mimic sweep`'s outputs: sweep.csv (one row per cell), summary.csv (per value combination: mean
// success over seeds with a 95 % interval), sweep.png (success against the first parameter) and
// the table on stdout.
#include "sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>
import mimic.core;
import mimic.learners.plot;
import mimic.learners.cli;

namespace mimic_cli::sweep {
namespace {
namespace plot = mimic::learners::plot;
namespace cli = mimic::learners::cli;

std::string num(double v) { return plot::short_number(v); }

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// Wilson 95 % interval of k successes in n trials (the single-seed fallback).
std::pair<double, double> wilson(double rate, int n) {
  if (n <= 0) return {std::nan(""), std::nan("")};
  const double z = 1.959963984540054, p = rate;
  const double den = 1 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / den;
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / den;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

struct Group {
  std::vector<std::string> values;  // (params)
  std::vector<const Cell*> cells;   // the finished ones
  int attempted = 0;
  double mean = std::nan(""), sd = std::nan(""), low = std::nan(""), high = std::nan(""), reward = std::nan("");
};

void summarise(Group& g) {
  const int n = static_cast<int>(g.cells.size());
  if (n == 0) return;
  double s = 0, r = 0;
  for (const Cell* c : g.cells) {
    s += c->success_rate;
    r += c->avg_reward_all;
  }
  g.mean = s / n;
  g.reward = r / n;
  if (n == 1) {
    g.sd = 0.0;
    g.low = g.cells[0]->wilson_low;
    g.high = g.cells[0]->wilson_high;
    if (!std::isfinite(g.low)) std::tie(g.low, g.high) = wilson(g.mean, g.cells[0]->episodes);
    return;
  }
  double ss = 0;
  for (const Cell* c : g.cells) ss += (c->success_rate - g.mean) * (c->success_rate - g.mean);
  g.sd = std::sqrt(ss / (n - 1));
  const double half = t_quantile_975(n - 1) * g.sd / std::sqrt(static_cast<double>(n));
  g.low = std::max(0.0, g.mean - half);
  g.high = std::min(1.0, g.mean + half);
}

bool numeric(const std::vector<std::string>& values, std::vector<double>& out) {
  out.clear();
  for (const auto& v : values) {
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(d)) return false;
    out.push_back(d);
  }
  return true;
}

}  // namespace

double t_quantile_975(int df) {
  static constexpr double kT[] = {12.706204736, 4.302652730, 3.182446305, 2.776445105, 2.570581836, 2.446911851,
                                  2.364624252,  2.306004135, 2.262157163, 2.228138852, 2.200985160, 2.178812830,
                                  2.160368656,  2.144786688, 2.131449546, 2.119905299, 2.109815578, 2.100922040,
                                  2.093024054,  2.085963447, 2.079613845, 2.073873068, 2.068657610, 2.063898562,
                                  2.059538553,  2.055529439, 2.051830516, 2.048407142, 2.045229642, 2.042272456};
  if (df < 1) return std::nan("");
  if (df <= 30) return kT[df - 1];
  // Beyond the table: the Cornish-Fisher expansion around z, exact to ~1e-4 for df > 30.
  const double z = 1.959963984540054;
  return z + (z * z * z + z) / (4.0 * df) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96.0 * df * df);
}

std::string cell_label(const std::vector<Param>& params, const std::vector<std::string>& values) {
  std::string s;
  for (std::size_t i = 0; i < params.size() && i < values.size(); ++i) {
    if (i) s += ", ";
    s += params[i].key + "=" + values[i];
  }
  return s;
}

bool read_cell_result(Cell& cell) {
  cell.ok = false;
  auto run = plot::read_run(cell.dir);
  if (!run || !run->final_eval) return false;
  const auto& f = *run->final_eval;
  cell.success_rate = f.success_rate;
  cell.wilson_low = f.wilson_low;
  cell.wilson_high = f.wilson_high;
  cell.avg_reward_success = f.avg_reward_success;
  cell.avg_reward_all = f.avg_reward_all;
  cell.episodes = f.episodes;
  std::ifstream times(cell.dir + "/" + kTimesFile);
  std::string key;
  double value = 0.0;
  while (times >> key >> value) {
    if (key == "wall_seconds") cell.seconds = value;
    if (key == "cpu_seconds") cell.cpu_seconds = value;
  }
  cell.ok = std::isfinite(cell.success_rate);
  return cell.ok;
}

int write_report(const std::string& out, const std::vector<Param>& params, const std::vector<Cell>& cells,
                 const std::string& caption, const std::string& title) {
  // Per-cell CSV.
  std::string csv;
  for (const auto& p : params) csv += csv_cell(p.key) + ",";
  csv +=
      "seed,status,success_rate,wilson_low,wilson_high,avg_reward_success,avg_reward_all,episodes,seconds,cpu_seconds,"
      "run\n";
  for (const auto& c : cells) {
    for (const auto& v : c.values) csv += csv_cell(v) + ",";
    csv += std::to_string(c.seed) + "," + (c.ok ? (c.reused ? "reused" : "ok") : "failed") + ",";
    if (c.ok) {
      csv += num(c.success_rate) + "," + num(c.wilson_low) + "," + num(c.wilson_high) + "," +
             num(c.avg_reward_success) + "," + num(c.avg_reward_all) + "," + std::to_string(c.episodes);
    } else {
      csv += ",,,,,";
    }
    char secs[64];
    std::snprintf(secs, sizeof secs, "%.2f,%.2f", c.seconds, c.cpu_seconds);
    csv += std::string(",") + secs + "," + csv_cell(c.dir) + "\n";
  }
  if (auto ok = cli::write_text_atomic(out + "/sweep.csv", csv); !ok) return cli::report(ok.error());

  // Groups in grid order (the first parameter varies slowest, as the cells were generated).
  std::vector<Group> groups;
  std::map<std::vector<std::string>, std::size_t> index;
  for (const auto& c : cells) {
    auto [it, fresh] = index.try_emplace(c.values, groups.size());
    if (fresh) groups.push_back(Group{c.values, {}, 0});
    Group& g = groups[it->second];
    ++g.attempted;
    if (c.ok) g.cells.push_back(&c);
  }
  for (auto& g : groups) summarise(g);
  std::string sum;
  for (const auto& p : params) sum += csv_cell(p.key) + ",";
  sum += "seeds,failed,success_mean,success_sd,ci95_low,ci95_high,interval,avg_reward_all_mean\n";
  for (const auto& g : groups) {
    for (const auto& v : g.values) sum += csv_cell(v) + ",";
    const int n = static_cast<int>(g.cells.size());
    sum += std::to_string(n) + "," + std::to_string(g.attempted - n) + ",";
    if (n > 0) {
      sum += num(g.mean) + "," + num(g.sd) + "," + num(g.low) + "," + num(g.high) + "," +
             (n >= 2 ? "student-t over seeds" : "wilson over episodes") + "," + num(g.reward) + "\n";
    } else {
      sum += ",,,,,\n";
    }
  }
  if (auto ok = cli::write_text_atomic(out + "/summary.csv", sum); !ok) return cli::report(ok.error());

  // The plot: x = the first parameter; one curve per combination of the others.
  plot::Chart chart;
  chart.title = title;
  chart.x_label = params[0].key;
  chart.y_label = "success rate";
  chart.y_min = -0.02;
  chart.y_max = 1.04;
  std::vector<double> xs;
  const bool is_num = numeric(params[0].values, xs);
  if (!is_num) {
    chart.x_categories = params[0].values;
    xs.clear();
    for (std::size_t i = 0; i < params[0].values.size(); ++i) xs.push_back(static_cast<double>(i));
  } else {
    const auto [lo, hi] = std::minmax_element(xs.begin(), xs.end());
    chart.x_log = *lo > 0 && *hi / *lo >= 50;
    if (xs.size() <= 12) chart.x_ticks = xs;  // tick exactly the swept values
  }
  std::map<std::vector<std::string>, std::size_t> curve_of;  // the other params' values → series
  std::vector<plot::Series> means, seeds;
  int max_seeds = 0;
  for (const auto& g : groups) {
    const std::vector<std::string> rest(g.values.begin() + 1, g.values.end());
    auto [it, fresh] = curve_of.try_emplace(rest, means.size());
    if (fresh) {
      plot::Series m;
      m.color = static_cast<int>(means.size());
      m.marker = plot::Marker::circle;
      std::vector<Param> rest_params(params.begin() + 1, params.end());
      m.label = rest.empty() ? "" : cell_label(rest_params, rest);
      means.push_back(m);
      plot::Series s;
      s.color = m.color;
      s.line = false;
      s.marker = plot::Marker::triangle;
      s.opacity = 0.45;
      s.dx = 9;  // beside the mean's error bar, not on it
      seeds.push_back(s);
    }
    const std::size_t xi = static_cast<std::size_t>(
        std::find(params[0].values.begin(), params[0].values.end(), g.values[0]) - params[0].values.begin());
    plot::Series& m = means[it->second];
    m.x.push_back(xs[xi]);
    m.y.push_back(g.mean);
    m.y_low.push_back(g.low);
    m.y_high.push_back(g.high);
    for (const Cell* c : g.cells) {
      seeds[it->second].x.push_back(xs[xi]);
      seeds[it->second].y.push_back(c->success_rate);
    }
    max_seeds = std::max(max_seeds, static_cast<int>(g.cells.size()));
  }
  if (means.size() == 1) {
    means[0].label = "mean over " + std::to_string(max_seeds) +
                     (max_seeds == 1 ? " seed (95 % Wilson)" : " seeds (95 % t interval)");
    seeds[0].label = "single seeds";
  }
  for (auto& s : seeds) chart.series.push_back(std::move(s));
  for (auto& m : means) chart.series.push_back(std::move(m));
  plot::Figure fig;
  fig.panels.push_back(std::move(chart));
  fig.caption = caption;
  if (auto ok = plot::write_png(out + "/sweep.png", fig); !ok) return cli::report(ok.error());

  // The table.
  std::printf("%-28s %5s  %-12s %-18s %-16s %s\n", "setting", "seeds", "success mean", "95% interval",
              "avg reward (all)", "max CPU s/run");
  for (const auto& g : groups) {
    const int n = static_cast<int>(g.cells.size());
    char iv[64] = "-";
    if (n > 0) std::snprintf(iv, sizeof iv, "[%.3f, %.3f]", g.low, g.high);
    double cpu = 0.0;
    for (const Cell* c : g.cells) cpu = std::max(cpu, c->cpu_seconds);
    std::printf("%-28s %5d  %-12s %-18s %-16s %.1f\n", cell_label(params, g.values).c_str(), n,
                n > 0 ? num(std::round(g.mean * 1e4) / 1e4).c_str() : "-", iv,
                n > 0 ? num(std::round(g.reward * 1e3) / 1e3).c_str() : "-", cpu);
  }
  std::printf("wrote %s/sweep.csv, %s/summary.csv, %s/sweep.png\n", out.c_str(), out.c_str(), out.c_str());
  return 0;
}

}  // namespace mimic_cli::sweep
