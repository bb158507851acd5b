// `vkmocap wrist train`: makes the wrist integration network's training data
// with the arm-only optimisation and trains it on the device.
// `vkmocap wrist apply`: FM-WI on a batch of bodies from an .npz.

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <random>

#include "compute/context.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"
#include "host/integrate/wrist_training.hpp"
#include "models/formats/npz.hpp"
#include "smplx/model.hpp"

namespace vkm::cli {
namespace {

using host::BodyParams;
namespace integrate = host::integrate;

struct WristArgs {
  std::string smplx = "data/smplx_default.npz", out, weights, input, per_arm;
  std::vector<std::string> poses;
  std::size_t samples = 60000;
  uint32_t epochs = 25, seed = 1;
  double test_fraction = 0.1;
  double max_shift = 0.5;
};

void bar(const char* what, std::size_t done, std::size_t total, double loss) {
  const int width = 30, filled = int(std::min<std::size_t>(width, done * width / std::max<std::size_t>(total, 1)));
  std::cerr << "\r" << what << " [" << std::string(filled, '#') << std::string(width - filled, ' ') << "] " << done << "/"
            << total;
  if (loss >= 0) std::cerr << "  loss " << std::scientific << std::setprecision(3) << loss << std::defaultfloat;
  std::cerr << std::flush;
  if (done == total) std::cerr << "\n";
}

const formats::NpyArray& array(const formats::NpzFile& f, const std::string& path, const std::string& key,
                               std::size_t rows, std::vector<std::size_t> tail) {
  auto it = f.find(key);
  if (it == f.end()) throw formats::FormatError(path + ": no '" + key + "' array");
  std::vector<std::size_t> want{rows};
  want.insert(want.end(), tail.begin(), tail.end());
  if (it->second.shape != want || it->second.values.size() != it->second.size()) {
    std::string shape;
    for (std::size_t d : want) shape += (shape.empty() ? "" : ", ") + std::to_string(d);
    throw formats::FormatError(path + ": '" + key + "' must have shape (" + shape + ")");
  }
  return it->second;
}

BodyParams body_from(const formats::NpzFile& f, const std::string& path, std::size_t b, std::size_t rows) {
  BodyParams p{};
  const auto& go = array(f, path, "global_orient", rows, {3});
  const auto& bp = array(f, path, "body_pose", rows, {63});
  p.body_pose.setZero(), p.left_hand_pose.setZero(), p.right_hand_pose.setZero(), p.betas.setZero();
  for (int i = 0; i < 3; ++i) p.global_orient[i] = float(go.values[b * 3 + std::size_t(i)]);
  for (int i = 0; i < 63; ++i) p.body_pose[i] = float(bp.values[b * 63 + std::size_t(i)]);
  if (f.count("betas")) {
    const auto& be = array(f, path, "betas", rows, {10});
    for (int i = 0; i < 10; ++i) p.betas[i] = float(be.values[b * 10 + std::size_t(i)]);
  }
  p.body_pose_72.setZero();
  p.body_pose_72.head<3>() = p.global_orient;
  p.body_pose_72.segment<63>(3) = p.body_pose;
  return p;
}

// Bodies of fitted photos (the NPZ `vkmocap run` writes, one row per person).
std::vector<BodyParams> read_poses(const std::vector<std::string>& paths) {
  std::vector<BodyParams> bodies;
  for (const std::string& path : paths) {
    const formats::NpzFile f = formats::read_npz(path);
    auto it = f.find("global_orient");
    if (it == f.end() || it->second.shape.size() != 2) throw formats::FormatError(path + ": no 'global_orient' (P, 3) array");
    for (std::size_t b = 0; b < it->second.shape[0]; ++b) bodies.push_back(body_from(f, path, b, it->second.shape[0]));
  }
  return bodies;
}

void print_evaluation(const char* what, const integrate::WristEvaluation& e) {
  std::cout << std::fixed << std::setprecision(3) << what << " (" << e.cases << " arms): wrist to target, in arm lengths: "
            << "copy-paste mean " << e.before_mean << " median " << e.before_median << "; FM-WI mean " << e.network_mean
            << " median " << e.network_median << "; arm-only optimisation mean " << e.optimiser_mean << " median "
            << e.optimiser_median << "; FM-WI vs optimisation: shoulder " << std::setprecision(1) << e.shoulder_angle_deg
            << " deg, elbow " << e.elbow_angle_deg << " deg\n";
}

int train(const GlobalOptions& global, const WristArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  const smplx::Model model = smplx::load_model(a.smplx);
  Context ctx(context_options(global));
  const host::fit::ArmFitter arms(model);
  integrate::WristDataOptions data;
  data.samples = a.samples;
  data.seed = a.seed;
  data.max_shift = a.max_shift;
  data.poses = read_poses(a.poses);
  std::vector<integrate::WristSample> samples = integrate::make_wrist_samples(
      arms, data, [](std::size_t d, std::size_t t, double) { bar("arm-only fits", d, t, -1); });
  // The held-out split: a seeded shuffle, the last test_fraction never trained on.
  std::mt19937 rng(a.seed * 31u + 7);
  for (std::size_t i = samples.size(); i > 1; --i) std::swap(samples[i - 1], samples[rng() % i]);
  const std::size_t test = std::size_t(std::round(double(samples.size()) * a.test_fraction));
  const std::vector<integrate::WristSample> held_out(samples.end() - std::ptrdiff_t(test), samples.end());
  samples.resize(samples.size() - test);
  integrate::WristTrainOptions options;
  options.epochs = a.epochs;
  options.seed = a.seed;
  const models::MlpWeights weights = integrate::train_wrist_network(
      ctx, samples, options, [](std::size_t d, std::size_t t, double loss) { bar("training", d, t, loss); });
  weights.save(a.out, {{"seed", double(a.seed)},
                       {"samples", double(a.samples)},
                       {"photo_arms", double(2 * data.poses.size())},
                       {"train", double(samples.size())},
                       {"test", double(held_out.size())},
                       {"epochs", double(a.epochs)},
                       {"max_shift", a.max_shift}});
  integrate::WristNetwork net(ctx, model, weights);
  print_evaluation("held-out", integrate::evaluate_wrist_network(net, held_out));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "wrote " << a.out << " (" << samples.size() << " training, " << held_out.size() << " held-out arms, seed "
            << a.seed << ", " << std::fixed << std::setprecision(1) << seconds << " s)\n";
  return kOk;
}

// One row per arm: its side and its index among that side's arms (the
// bodies' order), the network's input (the arm in the network's view and d)
// and the three distances, for finding the arms it misses.
void write_per_arm(const std::string& path, const std::vector<const std::vector<integrate::WristSample>*>& cases,
                   const std::vector<const integrate::WristEvaluation*>& results) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "side,case,in0,in1,in2,in3,in4,in5,d_x,d_y,copy_paste,fm_wi,optimisation\n";
  for (std::size_t k = 0; k < cases.size(); ++k)
    for (std::size_t i = 0; i < cases[k]->size(); ++i) {
      const integrate::WristSample& c = (*cases[k])[i];
      const auto& r = results[k]->per_case[i];
      out << (c.side == smplx::Side::right ? "right" : "left") << "," << i;
      for (int j = 0; j < 8; ++j) out << "," << c.input[j];
      out << "," << r.before << "," << r.network << "," << r.optimiser << "\n";
    }
  if (!out) throw std::runtime_error(path + ": write failed");
}

// Trained weights on arms of given bodies (both arms of each, a seeded shift each).
int evaluate(const GlobalOptions& global, const WristArgs& a) {
  const smplx::Model model = smplx::load_model(a.smplx);
  Context ctx(context_options(global));
  integrate::WristNetwork net(ctx, model, a.weights);
  integrate::WristDataOptions data;
  data.samples = 0;
  data.seed = a.seed;
  data.max_shift = a.max_shift;
  data.poses = read_poses(a.poses);
  if (data.poses.empty()) throw std::runtime_error("wrist evaluate: no bodies in the --poses files");
  const std::vector<integrate::WristSample> cases = integrate::make_wrist_samples(net.arms(), data);
  std::vector<integrate::WristSample> right, left;
  for (const integrate::WristSample& c : cases) (c.side == smplx::Side::right ? right : left).push_back(c);
  const integrate::WristEvaluation on_right = integrate::evaluate_wrist_network(net, right);
  const integrate::WristEvaluation on_left = integrate::evaluate_wrist_network(net, left);
  print_evaluation("right arms", on_right);
  print_evaluation("left arms", on_left);
  if (!a.per_arm.empty()) write_per_arm(a.per_arm, {&right, &left}, {&on_right, &on_left});
  return kOk;
}

int apply(const GlobalOptions& global, const WristArgs& a) {
  const formats::NpzFile in = formats::read_npz(a.input);
  auto go = in.find("global_orient");
  if (go == in.end() || go->second.shape.size() != 2) throw formats::FormatError(a.input + ": no 'global_orient' (B, 3) array");
  const std::size_t B = go->second.shape[0];
  const auto& camera = array(in, a.input, "camera", B, {3});
  const auto& target = array(in, a.input, "wrist_target", B, {2, 2});
  array(in, a.input, "betas", B, {10});
  const smplx::Model model = smplx::load_model(a.smplx);
  Context ctx(context_options(global));
  integrate::WristNetwork net(ctx, model, a.weights);
  struct Arm {
    std::size_t body;
    smplx::Side side;
  };
  std::vector<Arm> arms;
  std::vector<integrate::WristQuery> queries;
  std::vector<BodyParams> bodies;
  for (std::size_t b = 0; b < B; ++b) {
    bodies.push_back(body_from(in, a.input, b, B));
    // Crop units, scale first (the body module's camera): x = s * X + t.
    const host::fit::Camera cam(camera.values[3 * b], camera.values[3 * b + 1], camera.values[3 * b + 2]);
    for (int k = 0; k < 2; ++k) {  // [b][0] the left wrist (joint 20), [b][1] the right (joint 21)
      const Eigen::Vector2d t(target.values[4 * b + 2 * std::size_t(k)], target.values[4 * b + 2 * std::size_t(k) + 1]);
      if (!std::isfinite(t.x()) || !std::isfinite(t.y())) continue;  // NaN: leave that arm
      const smplx::Side side = k == 0 ? smplx::Side::left : smplx::Side::right;
      arms.push_back({b, side});
      queries.push_back({bodies.back(), cam, side, t});
    }
  }
  const std::vector<BodyParams> moved = net.apply(queries);
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const integrate::ArmJoints j = integrate::arm_joints(arms[i].side);
    for (int joint : {j.shoulder, j.elbow, j.wrist})
      bodies[arms[i].body].body_pose.segment<3>(3 * (joint - 1)) = moved[i].body_pose.segment<3>(3 * (joint - 1));
  }
  std::map<std::string, formats::NpzEntry> out;
  for (const auto& [key, value] : in)
    if (value.values.size() == value.size()) out[key] = formats::NpzEntry{value.shape, value.values, value.dtype == formats::DType::f4};
  formats::NpzEntry pose{{B, 63}, {}, in.at("body_pose").dtype == formats::DType::f4};
  for (const BodyParams& b : bodies)
    for (int i = 0; i < 63; ++i) pose.values.push_back(b.body_pose[i]);
  out["body_pose"] = std::move(pose);
  formats::write_npz(a.out, out);
  std::cout << "wrote " << a.out << ": " << arms.size() << " arm(s) of " << B << " body(ies) moved by the wrist network\n";
  return kOk;
}

}  // namespace

Command add_wrist_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("wrist", "the wrist integration network (FM-WI): train it, or apply it to bodies");
  sub->require_subcommand(1);
  auto a = std::make_shared<WristArgs>();
  CLI::App* tr = sub->add_subcommand("train", "make training data with the arm-only optimisation and train the network");
  tr->add_option("--smplx", a->smplx, "SMPL-X model .npz")->default_val("data/smplx_default.npz");
  tr->add_option("--out", a->out, "weights .npz to write")->required();
  tr->add_option("--samples", a->samples, "sampled arms (default 60000)")->check(CLI::Range(std::size_t(300), std::size_t(1000000)));
  tr->add_option("--epochs", a->epochs, "training epochs (default 25)")->check(CLI::Range(1u, 10000u));
  tr->add_option("--seed", a->seed, "seed of the data, the split and the initial weights (default 1)");
  tr->add_option("--max-shift", a->max_shift, "largest target shift, in arm lengths (default 0.5)")->check(CLI::Range(0.01, 2.0));
  tr->add_option("--poses", a->poses, "extra bodies to take arms from: NPZ files as `vkmocap run` writes")->check(CLI::ExistingFile);
  CLI::App* ap = sub->add_subcommand("apply", "FM-WI on a batch of bodies (README: file formats)");
  ap->add_option("--smplx", a->smplx, "SMPL-X model .npz")->default_val("data/smplx_default.npz");
  ap->add_option("--weights", a->weights, "wrist network weights")->default_val("data/wrist_default.npz");
  ap->add_option("--input", a->input, "bodies: global_orient, body_pose, betas, camera, wrist_target")->required()->check(CLI::ExistingFile);
  ap->add_option("--out", a->out, "output .npz")->required();
  CLI::App* ev = sub->add_subcommand("evaluate", "the network on the arms of given bodies (e.g. fits of photos)");
  ev->add_option("--smplx", a->smplx, "SMPL-X model .npz")->default_val("data/smplx_default.npz");
  ev->add_option("--weights", a->weights, "wrist network weights")->default_val("data/wrist_default.npz");
  ev->add_option("--poses", a->poses, "bodies: NPZ files as `vkmocap run` writes")->required()->check(CLI::ExistingFile);
  ev->add_option("--per-arm", a->per_arm, "also write one CSV row per arm (input, distances)");
  ev->add_option("--seed", a->seed, "seed of the targets' shifts (default 1)");
  ev->add_option("--max-shift", a->max_shift, "largest target shift, in arm lengths (default 0.5)")->check(CLI::Range(0.01, 2.0));
  return {sub, [&global, a, tr, ap, ev]() {
    if (tr->parsed()) return train(global, *a);
    if (ev->parsed()) return evaluate(global, *a);
    return apply(global, *a);
  }};
}

}  // namespace vkm::cli
