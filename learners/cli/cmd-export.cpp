// `mimic export --checkpoint C --format npz|safetensors [--out F] [--with-stats]`: the policy's
// weights under the handouts' PyTorch state_dict names (trunk.0.weight, trunk.0.bias, …;
// trunks.j.i.* for the autoregressive policy), float32, PyTorch shapes ([out, in] weights), so
//   sd = {k: torch.from_numpy(v) for k, v in numpy.load("final.npz").items()}
//   model.load_state_dict(sd)                     # strict: exactly the model's keys
// loads them into the course models. Nothing but the parameters goes in unless --with-stats.
// A diffusion checkpoint holds two copies of the U-Net: the evaluation (EMA) weights under the
// reference names and the raw optimiser weights as raw.<name>; --weights picks one (default ema),
// exported under the reference names either way, so a strict load_state_dict accepts both files.
#include "parse_args.h"

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>
import mimic.core;
import mimic.checkpoint;
import mimic.learners.cli;

namespace {
namespace core = mimic::core;
namespace ck = mimic::checkpoint;
namespace cli = mimic::learners::cli;

std::string default_out(const std::string& checkpoint, const std::string& format) {
  std::filesystem::path p(checkpoint);
  p.replace_extension(format == "npz" ? ".npz" : ".safetensors");
  return p.string();
}

constexpr std::string_view kRawPrefix = "raw.";

// The parameters to export: without `raw`, every tensor but the raw.* copies; with it, only those,
// renamed to the reference names (empty when the checkpoint has none).
std::vector<ck::NamedTensor> select_weights(const std::vector<ck::NamedTensor>& params, bool raw) {
  std::vector<ck::NamedTensor> out;
  for (const auto& t : params) {
    const bool is_raw = t.name.starts_with(kRawPrefix);
    if (is_raw != raw) continue;
    out.push_back(t);
    if (raw) out.back().name = t.name.substr(kRawPrefix.size());
  }
  return out;
}

int run(int argc, char** argv) {
  CLI::App app{"Export a checkpoint's weights under the handouts' PyTorch state_dict names (.npz or .safetensors).",
               "mimic export"};
  std::string path, format, out;
  std::string weights = "ema";
  bool with_stats = false, quiet = false;
  app.add_option("--checkpoint", path, "a checkpoint written by mimic train (runs/NAME/final.ckpt)")->required();
  app.add_option("--format", format, "npz (numpy.load) | safetensors (safetensors.torch.load_file)")->required();
  app.add_option("--out", out, "output file (default: the checkpoint path with .npz / .safetensors)");
  app.add_flag("--with-stats", with_stats,
               "also write the normalisation statistics (obs.mean, obs.std, action.mean, action.std) when the policy "
               "has them; they are not state_dict keys, so load_state_dict then needs strict=False");
  app.add_option("--weights", weights,
                 "diffusion checkpoints: ema (the evaluation weights, default) | raw (the pre-EMA optimiser weights, "
                 "under the same names)");
  app.add_flag("--quiet", quiet, "do not list the tensors");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;
  if (format != "npz" && format != "safetensors") {
    return cli::report(core::make_error(core::ErrorCode::invalid_argument,
                                        "unknown --format '" + format + "'; valid: npz, safetensors"));
  }
  if (weights != "ema" && weights != "raw") {
    return cli::report(
        core::make_error(core::ErrorCode::invalid_argument, "unknown --weights '" + weights + "'; valid: ema, raw"));
  }
  auto ckpt = ck::read_checkpoint(path);
  if (!ckpt) return cli::report(ckpt.error());
  if (ckpt->parameters.empty()) {
    return cli::report(
        core::make_error(core::ErrorCode::invalid_argument, "checkpoint " + path + ": holds no parameters"));
  }
  std::vector<ck::NamedTensor> tensors = select_weights(ckpt->parameters, weights == "raw");
  if (tensors.empty()) {
    return cli::report(
        core::make_error(core::ErrorCode::invalid_argument, "checkpoint " + path +
                                                                ": has no raw (pre-EMA) weights; --weights raw needs a "
                                                                "diffusion checkpoint saved with them"));
  }
  if (with_stats) {
    for (const auto& t : ckpt->normalization) tensors.push_back(t);
  }
  if (out.empty()) out = default_out(path, format);
  core::Expected<void> written;
  if (format == "npz") {
    written = ck::write_npz(out, tensors);
  } else {
    // "format": "pt" is what safetensors.torch.save_file writes; the rest says where the weights came from.
    std::map<std::string, std::string> meta = ckpt->metadata;
    meta["format"] = "pt";
    meta["architecture"] = ckpt->architecture;
    meta["source"] = "mimic export --checkpoint " + path;
    if (tensors.size() != ckpt->parameters.size()) meta["weights"] = weights;  // a diffusion checkpoint's ema | raw
    written = ck::write_safetensors(out, tensors, meta);
  }
  if (!written) return cli::report(written.error());
  if (!quiet) {
    for (const auto& t : tensors) {
      std::printf("%s %s %s\n", t.name.c_str(), ck::shape_string(t.shape).c_str(),
                  t.dtype == ck::DType::f32 ? "float32" : std::string(ck::dtype_name(t.dtype)).c_str());
    }
  }
  std::printf("wrote %s (%zu tensors)\n", out.c_str(), tensors.size());
  return 0;
}

[[maybe_unused]] const bool kAdded = cli::add_command(
    {"export", "write a checkpoint's weights as .npz / .safetensors under PyTorch state_dict names", &run});

}  // namespace
