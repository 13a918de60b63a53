module;
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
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

Resume::Resume(std::string dir, int every, std::vector<std::string> command)
    : dir_(std::move(dir)), schedule_(every, 10.0), command_(std::move(command)) {}

core::Expected<void> Resume::load() {
  auto s = resume::load(resume::path_in(dir_));
  if (!s) return s.error().with_context("--resume " + dir_);
  const auto kind = s->ckpt.metadata.find("resume.kind");
  if (kind == s->ckpt.metadata.end() || kind->second != "diffusion")
    return core::make_error(core::ErrorCode::mismatch, "--resume " + dir_ + ": the snapshot is not a diffusion run's");
  if (s->progress.command != command_)
    return core::make_error(core::ErrorCode::invalid_argument,
                            "--resume " + dir_ +
                                ": this run was started with other flags; "
                                "pass --resume alone to continue it as it was started");
  loaded_ = std::move(s->ckpt);
  return {};
}

core::Expected<void> Resume::start(Trainer& trainer, policies::DiffusionPolicy& policy, LoopState& st) {
  if (!loaded_) return {};
  const checkpoint::Checkpoint& c = *loaded_;
  auto fail = [&](const core::Error& e) { return e.with_context("--resume " + dir_); };
  auto ts = trainer.state();
  auto net = resume::get_net(c, "policy", policy.params().values(), ts.optimizer);
  if (!net) return fail(net.error());
  if ((ts.ema != nullptr) != (checkpoint::find_tensor(c.parameters, "ema.shadow") != nullptr))
    return fail(core::make_error(core::ErrorCode::mismatch, "resume snapshot and run disagree on EMA"));
  if (ts.ema != nullptr) {
    if (auto ok = resume::read_f32(c.parameters, "ema.shadow", ts.ema->shadow_mut()); !ok) return fail(ok.error());
    auto n = resume::read_counter(c, "ema.updates");
    if (!n) return fail(n.error());
    ts.ema->set_num_updates(*n);
  }
  auto epoch_n = resume::read_counter(c, "loop.epoch_n");
  if (!epoch_n) return fail(epoch_n.error());
  auto sum = resume::read_exact(c, "loop.epoch_sum"), best = resume::read_exact(c, "loop.best"),
       last = resume::read_exact(c, "loop.final_loss");
  for (const auto* v : {&sum, &best, &last})
    if (!*v) return fail(v->error());
  ts.steps = net->steps;
  ts.permutation = std::move(net->permutation);
  ts.cursor = net->position;
  ts.rng = core::Rng::from_state(c.rng_states.at("order"));
  st.next = ts.steps;
  st.epoch_n = *epoch_n;
  st.epoch_sum = *sum;
  st.best = *best;
  st.final_loss = *last;
  if (records_ != nullptr) {  // metrics.csv as it was at the snapshot (absent in older snapshots: a fresh file)
    const auto csv = c.metadata.find("records.csv");
    auto records_n = resume::read_counter(c, "records.n");
    auto records_sum = resume::read_exact(c, "records.sum");
    if (csv != c.metadata.end() && records_n && records_sum) records_->restore(csv->second, *records_sum, *records_n);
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
  checkpoint::Checkpoint c;
  c.architecture = policies::diffusion_spec_to_json(policy.spec());
  resume::put_net(c, "policy", policy.params().values(), ts.optimizer, ts.steps, ts.permutation, ts.cursor);
  if (ts.ema != nullptr) {
    const auto sh = ts.ema->shadow();
    c.parameters.push_back(checkpoint::NamedTensor::from_f32("ema.shadow", {static_cast<std::int64_t>(sh.size())}, sh));
    c.optimizer.counters["ema.updates"] = ts.ema->num_updates();
  }
  c.optimizer.counters["loop.epoch_n"] = st.epoch_n;
  c.metadata = {{"resume.kind", "diffusion"},
                {"loop.epoch_sum", resume::exact_text(st.epoch_sum)},
                {"loop.best", resume::exact_text(st.best)},
                {"loop.final_loss", resume::exact_text(st.final_loss)}};
  if (records_ != nullptr) {
    c.metadata["records.csv"] = records_->csv();
    c.metadata["records.sum"] = resume::exact_text(records_->pending_sum());
    c.optimizer.counters["records.n"] = records_->pending_count();
  }
  return resume::write_snapshot(resume::path_in(dir_), c, st.next, command_, ts.rng);
}

void Resume::finish() {
  std::error_code ec;
  std::filesystem::remove(resume::path_in(dir_), ec);
}

}  // namespace mimic::learners::diffusion
