// `vkmocap regress`: FrankMocap's body or hand module on already normalised
// NCHW crops (.npy, batch allowed), writing the raw outputs under the
// reference's names. `vkmocap inspect`: the tensors of a checkpoint.
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"
#include "host/cli/kernel_times.hpp"
#include "models/formats/checkpoint.hpp"
#include "models/regressors.hpp"

namespace vkm::cli {
namespace {

struct RegressArgs {
  std::string module = "body", checkpoint, input, out, hand_mean;
};

formats::NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw formats::FormatError(path + ": cannot open file");
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  return formats::parse_npy(bytes, path);
}

formats::NpzEntry entry(const models::RowMatrixF& m, std::vector<std::size_t> shape) {
  return formats::NpzEntry{std::move(shape), std::vector<double>(m.data(), m.data() + m.size()), true, false};
}

int run_regress(const GlobalOptions& global, const RegressArgs& a) {
  formats::NpyArray x = read_npy(a.input);
  if (x.shape.size() != 4 || x.shape[1] != 3 || x.shape[2] != 224 || x.shape[3] != 224 || x.shape[0] < 1)
    throw formats::FormatError(a.input + ": expected a (B, 3, 224, 224) array, normalised as the module's crops");
  const uint32_t batch = uint32_t(x.shape[0]);
  std::vector<float> images(x.values.begin(), x.values.end());
  formats::StateDict weights = formats::load_checkpoint(a.checkpoint);
  Context ctx(context_options(global));
  const std::size_t B = batch;
  std::map<std::string, formats::NpzEntry> out;
  if (a.module == "body") {
    models::BodyRegressor body(ctx, weights);
    models::BodyOutput r = body.run(images, batch);
    if (ctx.profiling()) {
      body.run(images, batch);  // warm: the first call also built the pipelines
      print_kernel_times(std::cout, *body.sequence());
    }
    out["pred_rotmat"] = formats::NpzEntry{{B, 24, 3, 3}, std::vector<double>(r.rotmat.begin(), r.rotmat.end()), true};
    out["pred_betas"] = entry(r.betas, {B, 10});
    out["pred_camera"] = entry(r.camera, {B, 3});
    out["smplx_global_orient"] = entry(r.smplx_global_orient, {B, 3});
    out["smplx_body_pose"] = entry(r.smplx_body_pose, {B, 63});
  } else {
    if (a.hand_mean.empty())
      throw Error("the hand module starts from FrankMocap's mean hand parameters: pass --hand-mean "
                  "extra_data/hand_module/mean_mano_params.pkl (from FrankMocap's data download)");
    models::HandRegressor hand(ctx, weights, models::read_hand_mean_pose(a.hand_mean));
    out["output_61"] = entry(hand.run(images, batch).output_61, {B, 61});
    if (ctx.profiling()) {
      hand.run(images, batch);
      print_kernel_times(std::cout, *hand.sequence());
    }
  }
  formats::write_npz(a.out, out);
  std::cout << "wrote " << a.out << " (" << a.module << " module, batch " << batch << ")\n";
  return kOk;
}

}  // namespace

Command add_regress_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("regress", "run FrankMocap's body or hand module on normalised NCHW crops");
  auto a = std::make_shared<RegressArgs>();
  sub->add_option("--module", a->module, "body or hand")->check(CLI::IsMember({"body", "hand"}));
  sub->add_option("--checkpoint", a->checkpoint, "PyTorch checkpoint (.pth/.pt, zip or legacy)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--input", a->input, "(B, 3, 224, 224) float32 .npy")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "output .npz")->required();
  sub->add_option("--hand-mean", a->hand_mean, "FrankMocap's mean_mano_params.pkl (hand module)")
      ->check(CLI::ExistingFile);
  return {sub, [&global, a]() { return run_regress(global, *a); }};
}

Command add_inspect_command(CLI::App& app, const GlobalOptions&) {
  CLI::App* sub = app.add_subcommand("inspect", "list the tensors of a checkpoint (name, shape, dtype) or the graph of a .tflite model");
  auto path = std::make_shared<std::string>();
  sub->add_option("checkpoint", *path, "checkpoint (.pth/.pt/.npz) or .tflite model")->required()->check(CLI::ExistingFile);
  return {sub, [path]() {
    if (path->size() > 7 && path->substr(path->size() - 7) == ".tflite") return inspect_tflite(*path);
    formats::StateDict sd = formats::load_checkpoint(*path);
    std::size_t total = 0;
    for (const auto& [name, t] : sd) {
      std::string shape = "(";
      for (std::size_t i = 0; i < t.shape.size(); ++i) shape += (i ? ", " : "") + std::to_string(t.shape[i]);
      std::cout << std::left << std::setw(48) << name << " " << std::setw(20) << shape + ")" << " " << t.dtype << "\n";
      total += std::size_t(t.numel());
    }
    std::cout << sd.size() << " tensors, " << total << " values\n";
    return int(kOk);
  }};
}

}  // namespace vkm::cli
