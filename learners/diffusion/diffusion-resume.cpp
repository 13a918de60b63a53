module;
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <system_error>
#include <utility>
#include <vector>
module mimic.learners.diffusion;
import mimic.core;
import mimic.checkpoint;
import mimic.optim;
import mimic.policies;
import mimic.learners.resume;

// Layout of a diffusion run's resume.ckpt (the generic checkpoint container). The keys that
// mimic.learners.resume::load reads ("resume.next", "resume.command", rng state "order") have the
// same meaning as for BC/DAgger/REINFORCE, so `mimic train --resume runs/NAME` alone re-dispatches
// the recorded command; everything else is diffusion's own:
//   parameters          "policy.values" (the whole slab, gaps included), "ema.shadow"
//   optimizer tensors   "policy.opt.<state>", "policy.perm" (i64)
//   optimizer counters  "policy.opt.t", "policy.steps", "policy.perm_pos", "ema.updates", "loop.epoch_n"
//   metadata            "loop.epoch_sum", "loop.best", "loop.final_loss" (%.17g, exact doubles), "resume.kind"
namespace mimic::learners::diffusion {

namespace {

namespace ck = checkpoint;
using core::ErrorCode;
using core::make_error;

std::string repr(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string path_of(const std::string& dir) { return dir + "/" + resume::kFileName; }

core::Expected<void> get_f32(const std::vector<ck::NamedTensor>& list, const std::string& name, std::span<float> out) {
  const auto* t = ck::find_tensor(list, name);
  if (t == nullptr) return make_error(ErrorCode::mismatch, "resume snapshot has no '" + name + "'");
  if (t->dtype != ck::DType::f32 || t->numel() != static_cast<std::int64_t>(out.size()))
    return make_error(ErrorCode::mismatch, "resume snapshot '" + name + "' has " + std::to_string(t->numel()) +
                                               " values, the run has " + std::to_string(out.size()) +
                                               " (another architecture or recipe?)");
  const auto v = t->f32();
  std::copy(v.begin(), v.end(), out.begin());
  return {};
}

core::Expected<std::int64_t> counter(const ck::Checkpoint& c, const std::string& name) {
  const auto it = c.optimizer.counters.find(name);
  if (it == c.optimizer.counters.end()) return make_error(ErrorCode::mismatch, "resume snapshot has no counter '" + name + "'");
  return it->second;
}

core::Expected<double> real(const ck::Checkpoint& c, const std::string& name) {
  const auto it = c.metadata.find(name);
  if (it == c.metadata.end()) return make_error(ErrorCode::mismatch, "resume snapshot has no '" + name + "'");
  return std::strtod(it->second.c_str(), nullptr);
}

}  // namespace

Resume::Resume(std::string dir, int every, std::vector<std::string> command)
    : dir_(std::move(dir)), schedule_(every, 10.0), command_(std::move(command)) {}

core::Expected<void> Resume::load() {
  auto s = resume::load(path_of(dir_));
  if (!s) return s.error().with_context("--resume " + dir_);
  const auto kind = s->ckpt.metadata.find("resume.kind");
  if (kind == s->ckpt.metadata.end() || kind->second != "diffusion")
    return make_error(ErrorCode::mismatch, "--resume " + dir_ + ": the snapshot is not a diffusion run's");
  if (s->progress.command != command_)
    return make_error(ErrorCode::invalid_argument, "--resume " + dir_ + ": this run was started with other flags; "
                                                   "pass --resume alone to continue it as it was started");
  loaded_ = std::move(s->ckpt);
  return {};
}

core::Expected<void> Resume::start(Trainer& trainer, policies::DiffusionPolicy& policy, LoopState& st) {
  if (!loaded_) return {};
  const ck::Checkpoint& c = *loaded_;
  auto fail = [&](const core::Error& e) { return e.with_context("--resume " + dir_); };
  auto ts = trainer.state();
  if (auto ok = get_f32(c.parameters, "policy.values", policy.params().values()); !ok) return fail(ok.error());
  for (const auto& view : ts.optimizer.state())
    if (auto ok = get_f32(c.optimizer.tensors, "policy.opt." + std::string(view.name), view.values); !ok) return fail(ok.error());
  if ((ts.ema != nullptr) != (ck::find_tensor(c.parameters, "ema.shadow") != nullptr))
    return fail(make_error(ErrorCode::mismatch, "resume snapshot and run disagree on EMA"));
  if (ts.ema != nullptr) {
    if (auto ok = get_f32(c.parameters, "ema.shadow", ts.ema->shadow_mut()); !ok) return fail(ok.error());
    auto n = counter(c, "ema.updates");
    if (!n) return fail(n.error());
    ts.ema->set_num_updates(*n);
  }
  const auto* perm = ck::find_tensor(c.optimizer.tensors, "policy.perm");
  if (perm == nullptr || perm->dtype != ck::DType::i64)
    return fail(make_error(ErrorCode::mismatch, "resume snapshot has no int64 'policy.perm'"));
  auto opt_t = counter(c, "policy.opt.t"), steps = counter(c, "policy.steps"), pos = counter(c, "policy.perm_pos"),
       epoch_n = counter(c, "loop.epoch_n");
  for (const auto* v : {&opt_t, &steps, &pos, &epoch_n})
    if (!*v) return fail(v->error());
  auto sum = real(c, "loop.epoch_sum"), best = real(c, "loop.best"), last = real(c, "loop.final_loss");
  for (const auto* v : {&sum, &best, &last})
    if (!*v) return fail(v->error());
  ts.optimizer.set_step_count(*opt_t);
  ts.steps = *steps;
  const auto pv = perm->i64();
  ts.permutation.assign(pv.begin(), pv.end());
  ts.cursor = *pos;
  ts.rng = core::Rng::from_state(c.rng_states.at("order"));
  st.next = *steps;
  st.epoch_n = *epoch_n;
  st.epoch_sum = *sum;
  st.best = *best;
  st.final_loss = *last;
  if (records_ != nullptr) {  // metrics.csv as it was at the snapshot (absent in older snapshots: a fresh file)
    const auto csv = c.metadata.find("records.csv");
    auto n = counter(c, "records.n");
    auto sum = real(c, "records.sum");
    if (csv != c.metadata.end() && n && sum) records_->restore(csv->second, *sum, *n);
  }
  resumed_ = true;
  std::fprintf(stderr, "resuming %s after %lld steps\n", dir_.c_str(), static_cast<long long>(st.next));
  return {};
}

core::Expected<void> Resume::after_step(Trainer& trainer, const policies::DiffusionPolicy& policy, const LoopState& st,
                                        std::int64_t total) {
  // The plain progress line (stderr), ~20 per run.
  if (st.next % std::max<std::int64_t>(1, total / 20) == 0)
    std::fprintf(stderr, "diffusion: step %lld/%lld\n", static_cast<long long>(st.next), static_cast<long long>(total));
  if (!schedule_.due(static_cast<int>(st.next), static_cast<int>(total))) return {};
  auto ts = trainer.state();
  ck::Checkpoint c;
  c.architecture = policies::diffusion_spec_to_json(policy.spec());
  const auto values = policy.params().values();
  c.parameters.push_back(ck::NamedTensor::from_f32("policy.values", {static_cast<std::int64_t>(values.size())}, values));
  if (ts.ema != nullptr) {
    const auto sh = ts.ema->shadow();
    c.parameters.push_back(ck::NamedTensor::from_f32("ema.shadow", {static_cast<std::int64_t>(sh.size())}, sh));
    c.optimizer.counters["ema.updates"] = ts.ema->num_updates();
  }
  for (const auto& view : ts.optimizer.state())
    c.optimizer.tensors.push_back(ck::NamedTensor::from_f32("policy.opt." + std::string(view.name),
                                                            {static_cast<std::int64_t>(view.values.size())}, view.values));
  c.optimizer.tensors.push_back(
      ck::NamedTensor::from_i64("policy.perm", {static_cast<std::int64_t>(ts.permutation.size())}, ts.permutation));
  c.optimizer.counters["policy.opt.t"] = ts.optimizer.step_count();
  c.optimizer.counters["policy.steps"] = ts.steps;
  c.optimizer.counters["policy.perm_pos"] = ts.cursor;
  c.optimizer.counters["loop.epoch_n"] = st.epoch_n;
  c.rng_states["order"] = ts.rng.state();
  std::string command;
  for (std::size_t i = 0; i < command_.size(); ++i) command += (i ? "\n" : "") + command_[i];
  c.metadata = {{"resume.kind", "diffusion"},
                {"resume.next", std::to_string(st.next)},
                {"resume.command", command},
                {"loop.epoch_sum", repr(st.epoch_sum)},
                {"loop.best", repr(st.best)},
                {"loop.final_loss", repr(st.final_loss)}};
  if (records_ != nullptr) {
    c.metadata["records.csv"] = records_->csv();
    c.metadata["records.sum"] = repr(records_->pending_sum());
    c.optimizer.counters["records.n"] = records_->pending_count();
  }
  return ck::write_checkpoint(path_of(dir_), c);
}

void Resume::finish() {
  std::error_code ec;
  std::filesystem::remove(path_of(dir_), ec);
}

}  // namespace mimic::learners::diffusion
