module;
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <utility>
#include <vector>
module mimic.learners.resume;
import mimic.core;
import mimic.checkpoint;
import mimic.nn;
import mimic.optim;
import mimic.policies;
import mimic.learners.common;

// Layout of resume.ckpt (the generic checkpoint container, modules/checkpoint/FORMAT.md):
//   parameters          "policy.values", "baseline.values": whole ParamSet slabs (alignment gaps included)
//   optimizer tensors   "<net>.opt.<state>" (exp_avg, exp_avg_sq, ...), "<net>.perm" (i64 sampler permutation),
//                       "dagger.obs", "dagger.actions" (the aggregated data, float32 like the training copy)
//   optimizer counters  "<net>.opt.t", "<net>.steps", "<net>.perm_pos"
//   rng states          "order"
//   metadata            "resume.next", "resume.best", "resume.saved_best", "resume.last_good_epoch",
//                       "resume.metrics_csv", "resume.command" (arguments joined by '\n')
namespace mimic::learners::resume {
namespace {

namespace ck = checkpoint;
using core::ErrorCode;
using core::make_error;

const ck::NamedTensor* need(std::span<const ck::NamedTensor> list, const std::string& name, core::Error& err) {
  const ck::NamedTensor* t = ck::find_tensor(list, name);
  if (!t) err = make_error(ErrorCode::mismatch, "resume snapshot has no '" + name + "' (saved by another algorithm?)");
  return t;
}

std::string meta(const ck::Checkpoint& c, const std::string& key) {
  const auto it = c.metadata.find(key);
  return it == c.metadata.end() ? std::string() : it->second;
}

core::Expected<void> get_trained_net(const ck::Checkpoint& c, const std::string& net, policies::Policy& p, Trainer& t) {
  auto got = get_net(c, net, p.params().values(), t.optimizer());
  if (!got) return got.error();
  t.restore(got->steps, std::move(got->permutation), got->position);
  return {};
}

}  // namespace

std::string path_in(const std::string& dir) { return dir + "/" + kFileName; }

std::string exact_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void put_net(ck::Checkpoint& c, const std::string& net, std::span<const float> values, optim::Optimizer& opt,
             std::int64_t steps, std::span<const std::int64_t> permutation, std::int64_t position) {
  c.parameters.push_back(
      ck::NamedTensor::from_f32(net + ".values", {static_cast<std::int64_t>(values.size())}, values));
  for (const auto& view : opt.state()) {
    c.optimizer.tensors.push_back(ck::NamedTensor::from_f32(
        net + ".opt." + std::string(view.name), {static_cast<std::int64_t>(view.values.size())}, view.values));
  }
  c.optimizer.tensors.push_back(
      ck::NamedTensor::from_i64(net + ".perm", {static_cast<std::int64_t>(permutation.size())}, permutation));
  c.optimizer.counters[net + ".opt.t"] = opt.step_count();
  c.optimizer.counters[net + ".steps"] = steps;
  c.optimizer.counters[net + ".perm_pos"] = position;
}

core::Expected<NetProgress> get_net(const ck::Checkpoint& c, const std::string& net, std::span<float> values,
                                    optim::Optimizer& opt) {
  if (auto ok = read_f32(c.parameters, net + ".values", values); !ok) return ok.error();
  for (const auto& view : opt.state()) {
    if (auto ok = read_f32(c.optimizer.tensors, net + ".opt." + std::string(view.name), view.values); !ok)
      return ok.error();
  }
  auto opt_t = read_counter(c, net + ".opt.t");
  auto steps = read_counter(c, net + ".steps");
  auto pos = read_counter(c, net + ".perm_pos");
  if (!opt_t) return opt_t.error();
  if (!steps) return steps.error();
  if (!pos) return pos.error();
  core::Error err;
  const ck::NamedTensor* perm = need(c.optimizer.tensors, net + ".perm", err);
  if (!perm) return err;
  if (perm->dtype != ck::DType::i64)
    return make_error(ErrorCode::mismatch, "resume snapshot '" + net + ".perm' is not int64");
  const auto pv = perm->i64();
  opt.set_step_count(*opt_t);
  return NetProgress{*steps, std::vector<std::int64_t>(pv.begin(), pv.end()), *pos};
}

core::Expected<void> read_f32(std::span<const ck::NamedTensor> list, const std::string& name, std::span<float> out) {
  core::Error err;
  const ck::NamedTensor* t = need(list, name, err);
  if (!t) return err;
  if (t->dtype != ck::DType::f32 || t->numel() != static_cast<std::int64_t>(out.size())) {
    return make_error(ErrorCode::mismatch, "resume snapshot '" + name + "' has " + std::to_string(t->numel()) +
                                               " values, the run has " + std::to_string(out.size()) +
                                               " (a different architecture?)");
  }
  const auto v = t->f32();
  std::copy(v.begin(), v.end(), out.begin());
  return {};
}

core::Expected<std::int64_t> read_counter(const ck::Checkpoint& c, const std::string& name) {
  const auto it = c.optimizer.counters.find(name);
  if (it == c.optimizer.counters.end())
    return make_error(ErrorCode::mismatch, "resume snapshot has no counter '" + name + "'");
  return it->second;
}

core::Expected<double> read_exact(const ck::Checkpoint& c, const std::string& name) {
  const auto it = c.metadata.find(name);
  if (it == c.metadata.end()) return make_error(ErrorCode::mismatch, "resume snapshot has no '" + name + "'");
  return std::strtod(it->second.c_str(), nullptr);
}

core::Expected<void> write_snapshot(const std::string& path, ck::Checkpoint& c, std::int64_t next,
                                    const std::vector<std::string>& command, const core::Rng& order) {
  std::string joined;
  for (std::size_t i = 0; i < command.size(); ++i) joined += (i ? "\n" : "") + command[i];
  c.metadata["resume.next"] = std::to_string(next);
  c.metadata["resume.command"] = joined;
  c.rng_states["order"] = order.state();
  return ck::write_checkpoint(path, c);
}

core::Expected<void> save(const std::string& path, const Loop& loop, const Progress& progress) {
  core::check(loop.policy && loop.trainer && loop.order, "resume::save: policy, trainer and order are required");
  ck::Checkpoint c;
  c.architecture = policies::spec_to_json(loop.policy->spec());
  auto put_trained_net = [&c](const std::string& net, policies::Policy& p, Trainer& t) {
    put_net(c, net, p.params().values(), t.optimizer(), t.steps(), t.permutation(), t.permutation_position());
  };
  put_trained_net("policy", *loop.policy, *loop.trainer);
  if (loop.baseline) {
    core::check(loop.baseline_trainer != nullptr, "resume::save: a baseline needs its trainer");
    put_trained_net("baseline", *loop.baseline, *loop.baseline_trainer);
  }
  if (loop.data) {
    const auto& d = *loop.data;
    const auto n = static_cast<std::int64_t>(d.size());
    c.optimizer.tensors.push_back(ck::NamedTensor::from_f32("dagger.obs", {n, d.obs_dim}, d.obs));
    c.optimizer.tensors.push_back(ck::NamedTensor::from_f32("dagger.actions", {n, d.act_dim}, d.actions));
  }
  c.metadata = {{"resume.best", exact_text(progress.best)},
                {"resume.saved_best", progress.saved_best ? "true" : "false"},
                {"resume.last_good_epoch", std::to_string(progress.last_good_epoch)},
                {"resume.metrics_csv", progress.metrics_csv}};
  return write_snapshot(path, c, progress.next, progress.command, *loop.order);
}

core::Expected<Snapshot> load(const std::string& path) {
  auto c = ck::read_checkpoint(path);
  if (!c) return c.error();
  Snapshot s;
  s.ckpt = std::move(*c);
  const std::string next = meta(s.ckpt, "resume.next");
  if (next.empty() || !s.ckpt.rng_states.contains("order")) {
    return make_error(ErrorCode::corrupt,
                      "checkpoint " + path + ": not a resume snapshot (no resume.next / order state)");
  }
  s.progress.next = std::atoi(next.c_str());
  s.progress.best = std::strtod(meta(s.ckpt, "resume.best").c_str(), nullptr);
  s.progress.saved_best = meta(s.ckpt, "resume.saved_best") == "true";
  s.progress.last_good_epoch = std::atoi(meta(s.ckpt, "resume.last_good_epoch").c_str());
  s.progress.metrics_csv = meta(s.ckpt, "resume.metrics_csv");
  const std::string command = meta(s.ckpt, "resume.command");
  std::size_t start = 0;
  while (start <= command.size() && !command.empty()) {
    const auto nl = command.find('\n', start);
    s.progress.command.push_back(command.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  return s;
}

core::Expected<void> restore(const Snapshot& s, const Loop& loop) {
  core::check(loop.policy && loop.trainer && loop.order, "resume::restore: policy, trainer and order are required");
  if (auto ok = get_trained_net(s.ckpt, "policy", *loop.policy, *loop.trainer); !ok) return ok;
  if (loop.baseline) {
    core::check(loop.baseline_trainer != nullptr, "resume::restore: a baseline needs its trainer");
    if (auto ok = get_trained_net(s.ckpt, "baseline", *loop.baseline, *loop.baseline_trainer); !ok) return ok;
  }
  if (loop.data) {
    core::Error err;
    const ck::NamedTensor* obs = need(s.ckpt.optimizer.tensors, "dagger.obs", err);
    const ck::NamedTensor* act = obs ? need(s.ckpt.optimizer.tensors, "dagger.actions", err) : nullptr;
    if (!obs || !act) return err;
    if (obs->shape.size() != 2 || act->shape.size() != 2 || obs->shape[1] != loop.data->obs_dim ||
        act->shape[1] != loop.data->act_dim || obs->shape[0] != act->shape[0]) {
      return make_error(ErrorCode::mismatch, "resume snapshot: DAgger data of shape " + ck::shape_string(obs->shape) +
                                                 " / " + ck::shape_string(act->shape) + " does not fit obs_dim " +
                                                 std::to_string(loop.data->obs_dim) + " / act_dim " +
                                                 std::to_string(loop.data->act_dim));
    }
    const auto o = obs->f32();
    const auto a = act->f32();
    loop.data->obs.assign(o.begin(), o.end());
    loop.data->actions.assign(a.begin(), a.end());
  }
  *loop.order = core::Rng::from_state(s.ckpt.rng_states.at("order"));
  return {};
}

Schedule::Schedule(int every, double seconds)
    : every_(every), seconds_(seconds), last_(std::chrono::steady_clock::now()) {}

bool Schedule::due(int next, int total) {
  if (next >= total) return false;
  if (every_ > 0) return next % every_ == 0;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() < seconds_) return false;
  last_ = now;
  return true;
}

}  // namespace mimic::learners::resume
