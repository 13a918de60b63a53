// `mimic export`: the npz / safetensors files hold exactly the checkpoint's parameters, under the
// handouts' state_dict names, bit for bit; bad input is exit 2 and nothing is written.
#include <gtest/gtest.h>

#include "extras_fixture.h"

#include <filesystem>
#include <map>
#include <string>
#include <vector>
import mimic.core;
import mimic.checkpoint;

namespace ck = mimic::checkpoint;
namespace fs = std::filesystem;

TEST(CliExport, NpzHoldsTheStateDictBitwise) {
  const auto run = extras::tiny_run("gaussian", "export-gaussian");
  const auto out = extras::scratch() / "g.npz";
  const auto r = run_mimic::run(
      {"export", "--checkpoint", (run / "final.ckpt").string(), "--format", "npz", "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("trunk.0.weight [128, 11] float32"), std::string::npos) << r.out;
  auto ckpt = ck::read_checkpoint((run / "final.ckpt").string());
  ASSERT_TRUE(ckpt);
  auto npz = ck::read_npz(out.string());
  ASSERT_TRUE(npz) << npz.error().describe();
  ASSERT_EQ(npz->size(), ckpt->parameters.size());
  const std::vector<std::string> names = {"trunk.0.weight", "trunk.0.bias",   "trunk.2.weight",
                                          "trunk.2.bias",   "trunk.4.weight", "trunk.4.bias"};
  for (std::size_t i = 0; i < npz->size(); ++i) {
    EXPECT_EQ((*npz)[i].name, names[i]);
    EXPECT_TRUE((*npz)[i] == ckpt->parameters[i]) << (*npz)[i].name;
  }
  // mimic_gaussian: [out, in] weights of mlp(11, 128, 2·2, 2).
  EXPECT_EQ((*npz)[4].shape, (std::vector<std::int64_t>{4, 128}));
}

TEST(CliExport, SafetensorsCarriesMetadata) {
  const auto run = extras::tiny_run("gaussian", "export-gaussian");
  const auto r =
      run_mimic::run({"export", "--checkpoint", (run / "final.ckpt").string(), "--format", "safetensors", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto out = run / "final.safetensors";  // the default name
  ASSERT_TRUE(fs::exists(out));
  std::map<std::string, std::string> meta;
  auto st = ck::read_safetensors(out.string(), &meta);
  ASSERT_TRUE(st) << st.error().describe();
  EXPECT_EQ(st->size(), 6u);
  EXPECT_EQ(meta["format"], "pt");
  EXPECT_EQ(meta["env"], "reacher-v4");
  EXPECT_NE(meta["architecture"].find("gaussian"), std::string::npos);
}

TEST(CliExport, AutoregressiveUsesTrunksNames) {
  const auto run = extras::tiny_run("autoregressive", "export-ar");
  const auto out = extras::scratch() / "ar.npz";
  const auto r = run_mimic::run(
      {"export", "--checkpoint", (run / "final.ckpt").string(), "--format", "npz", "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  auto npz = ck::read_npz(out.string());
  ASSERT_TRUE(npz);
  ASSERT_EQ(npz->size(), 12u);  // 2 dims x 3 Linear x (weight, bias)
  EXPECT_EQ((*npz)[0].name, "trunks.0.0.weight");
  EXPECT_EQ((*npz)[0].shape, (std::vector<std::int64_t>{128, 11}));
  EXPECT_EQ((*npz)[6].name, "trunks.1.0.weight");
  EXPECT_EQ((*npz)[6].shape, (std::vector<std::int64_t>{128, 12}));  // state + the previous dim
  EXPECT_EQ((*npz)[11].name, "trunks.1.4.bias");
  EXPECT_EQ((*npz)[11].shape, (std::vector<std::int64_t>{10}));  // 10 bins
}

TEST(CliExport, BadInputIsExitTwoAndWritesNothing) {
  const auto missing = (extras::scratch() / "no-such.ckpt").string();
  auto r = run_mimic::run({"export", "--checkpoint", missing, "--format", "npz"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(extras::scratch() / "no-such.npz"));
  const auto run = extras::tiny_run("gaussian", "export-gaussian");
  r = run_mimic::run({"export", "--checkpoint", (run / "final.ckpt").string(), "--format", "pickle"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("valid: npz, safetensors"), std::string::npos) << r.err;
  // A corrupt checkpoint (one flipped byte) is refused with the path and the cause.
  const auto bad = extras::scratch() / "corrupt.ckpt";
  std::string bytes = extras::slurp(run / "final.ckpt");
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x40);
  std::ofstream(bad, std::ios::binary) << bytes;
  r = run_mimic::run(
      {"export", "--checkpoint", bad.string(), "--format", "npz", "--out", (extras::scratch() / "c.npz").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(extras::scratch() / "c.npz"));
}

// A diffusion checkpoint keeps the EMA (evaluation) weights under the reference names and the raw
// optimiser weights as raw.<name>: the export holds one set under the reference names, so PyTorch's
// strict load_state_dict takes it (ema by default, raw with --weights raw).
TEST(CliExport, DiffusionExportsOneWeightSetUnderTheReferenceNames) {
  const auto dir = extras::scratch() / "export-diffusion";
  const auto t = run_mimic::run({"train",
                                 "--env",
                                 "reacher-v4",
                                 "--algo",
                                 "diffusion",
                                 "--policy",
                                 "diffusion",
                                 "--recipe",
                                 "maniskill",
                                 "--expert-episodes",
                                 "4",
                                 "--set",
                                 "total_iters=40",
                                 "--set",
                                 "batch_size=16",
                                 "--set",
                                 "down_dims=16,32",
                                 "--set",
                                 "embed_dim=16",
                                 "--set",
                                 "eval_every=0",
                                 "--set",
                                 "eval_episodes=2",
                                 "--set",
                                 "ema=1",
                                 "--out",
                                 dir.string()});
  ASSERT_EQ(t.status, 0) << t.err;
  const auto ckpt_path = (dir / "final.ckpt").string();
  auto ckpt = ck::read_checkpoint(ckpt_path);
  ASSERT_TRUE(ckpt);
  std::map<std::string, const ck::NamedTensor*> by_name;
  for (const auto& p : ckpt->parameters) by_name[p.name] = &p;
  auto exported = [&](const std::vector<std::string>& extra, const std::string& file) {
    std::vector<std::string> args = {"export", "--checkpoint", ckpt_path, "--format",
                                     "npz",    "--quiet",      "--out",   (dir / file).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_mimic::run(args);
    EXPECT_EQ(r.status, 0) << r.err;
    auto npz = ck::read_npz((dir / file).string());
    EXPECT_TRUE(npz) << (npz ? "" : npz.error().describe());
    return npz ? *npz : std::vector<ck::NamedTensor>{};
  };
  const auto ema = exported({}, "ema.npz");
  const auto raw = exported({"--weights", "raw"}, "raw.npz");
  ASSERT_FALSE(ema.empty());
  ASSERT_EQ(ema.size(), raw.size());
  ASSERT_EQ(ema.size() * 2, ckpt->parameters.size());  // the checkpoint has both sets
  int differ = 0;
  for (std::size_t i = 0; i < ema.size(); ++i) {
    SCOPED_TRACE(ema[i].name);
    EXPECT_EQ(ema[i].name.rfind("raw.", 0), std::string::npos);
    EXPECT_EQ(raw[i].name, ema[i].name);  // the same state_dict keys, in the same order
    ASSERT_TRUE(by_name.count(ema[i].name) && by_name.count("raw." + ema[i].name));
    EXPECT_TRUE(ema[i] == *by_name[ema[i].name]);  // bit for bit
    auto stored_raw = *by_name["raw." + ema[i].name];
    stored_raw.name = ema[i].name;
    EXPECT_TRUE(raw[i] == stored_raw);
    differ += !(raw[i] == ema[i]);
  }
  EXPECT_GT(differ, 0);  // EMA after 40 steps is not the raw weights
  // --weights raw on a checkpoint without raw weights, or an unknown choice: exit 2, nothing written.
  const auto gauss = extras::tiny_run("gaussian", "export-gaussian");
  const auto none = dir / "none.npz";
  auto r = run_mimic::run({"export", "--checkpoint", (gauss / "final.ckpt").string(), "--format", "npz", "--weights",
                           "raw", "--out", none.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("raw"), std::string::npos) << r.err;
  r = run_mimic::run(
      {"export", "--checkpoint", ckpt_path, "--format", "npz", "--weights", "shadow", "--out", none.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("shadow"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(none));
}
