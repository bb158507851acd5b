#include "host/integrate/wrist_training.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "models/rotations.hpp"

namespace vkm::host::integrate {
namespace {

// Uniform in [lo, hi) from the generator's raw words (independent of the library's distributions).
double uniform(std::mt19937& rng, double lo, double hi) { return lo + (hi - lo) * (double(rng()) / 4294967296.0); }

Eigen::Vector3f aa(const Eigen::Matrix3f& R) { return models::matrix_to_axis_angle(R); }
Eigen::Matrix3f rot(const Eigen::Vector3f& r) { return models::axis_angle_to_matrix(r); }

WristSample make_sample(const fit::ArmFitter& arms, const BodyParams& body, smplx::Side side, std::mt19937& rng,
                        double max_shift) {
  WristSample s;
  s.body = body;
  s.side = side;
  const double scale = uniform(rng, 80, 130);  // crop pixels per metre: a body filling the 224 crop
  s.camera = {scale, 112 + uniform(rng, -20, 20), 112 + uniform(rng, -20, 20)};
  const double reach = scale * arms.arm_length(body, side);
  const double r = max_shift * std::sqrt(uniform(rng, 0, 1)), phi = uniform(rng, 0, 2 * M_PI);
  s.shift = reach * r * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  const BodyParams fitted = arms.fit(body, s.camera, side, s.shift);
  const ArmPose before = arm_of(body, side);
  s.fitted = arm_of(fitted, side);
  const ArmView view = arm_view(body, side);
  s.input = encode_arm(before, s.shift / reach, view);
  s.target = arm_change(before, s.fitted, view);
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double angle_deg(const Eigen::Matrix3f& a, const Eigen::Matrix3f& b) {
  return double(aa(a.transpose() * b).norm()) * 180 / M_PI;
}

}  // namespace

BodyParams sample_body(std::mt19937& rng) {
  BodyParams b{};
  b.body_pose.setZero();
  b.left_hand_pose.setZero(), b.right_hand_pose.setZero(), b.betas.setZero();
  b.right_wrist_local = b.left_wrist_local = Eigen::Matrix3f::Identity();
  // Upright (pi about x: model y up is image y down), turned any way about
  // the vertical (people walk away from the camera too) and leaning a little.
  const Eigen::Matrix3f global = rot(Eigen::Vector3f(float(M_PI), 0, 0)) *
                                 rot(Eigen::Vector3f(0, float(uniform(rng, -M_PI, M_PI)), 0)) *
                                 rot(Eigen::Vector3f(float(uniform(rng, -0.3, 0.3)), 0, float(uniform(rng, -0.2, 0.2))));
  b.global_orient = aa(global);
  auto set = [&](int joint, Eigen::Vector3f r) { b.body_pose.segment<3>(3 * (joint - 1)) = r; };
  auto small = [&](double s) {
    return Eigen::Vector3f(float(uniform(rng, -s, s)), float(uniform(rng, -s, s)), float(uniform(rng, -s, s)));
  };
  for (int j : {int(smplx::kSpine1), int(smplx::kSpine2), int(smplx::kSpine3)}) set(j, small(0.25));
  set(smplx::kRightCollar, small(0.4));
  set(smplx::kLeftCollar, small(0.2));
  set(smplx::kRightShoulder, Eigen::Vector3f(float(uniform(rng, -1.2, 1.2)), float(uniform(rng, -1.5, 1.5)),
                                             float(uniform(rng, -1.5, 1.5))));
  // The right elbow bends about its y axis, positively (the optimiser's hinge prior).
  set(smplx::kRightElbow, Eigen::Vector3f(float(uniform(rng, -0.2, 0.2)), float(uniform(rng, 0.0, 2.5)),
                                          float(uniform(rng, -0.2, 0.2))));
  set(smplx::kLeftShoulder, small(0.8));
  set(smplx::kLeftElbow, Eigen::Vector3f(0, float(uniform(rng, -2.3, 0.0)), 0));
  b.body_pose_72.setZero();
  b.body_pose_72.head<3>() = b.global_orient;
  b.body_pose_72.segment<63>(3) = b.body_pose;
  return b;
}

std::vector<WristSample> make_wrist_samples(const fit::ArmFitter& arms, const WristDataOptions& o,
                                            const Progress& progress) {
  std::mt19937 rng(o.seed);
  std::vector<WristSample> samples;
  samples.reserve(o.samples + 2 * o.poses.size());
  // Arms of the given bodies first (both arms of each, each with its own shift), then sampled right arms.
  for (const BodyParams& body : o.poses)
    for (smplx::Side side : {smplx::Side::right, smplx::Side::left}) samples.push_back(make_sample(arms, body, side, rng, o.max_shift));
  const std::size_t total = samples.size() + o.samples;
  while (samples.size() < total) {
    samples.push_back(make_sample(arms, sample_body(rng), smplx::Side::right, rng, o.max_shift));
    if (progress && (samples.size() % 256 == 0 || samples.size() == total)) progress(samples.size(), total, -1);
  }
  return samples;
}

models::MlpWeights train_wrist_network(Context& ctx, const std::vector<WristSample>& train, const WristTrainOptions& o,
                                       const Progress& progress) {
  if (train.size() < o.batch) throw std::runtime_error("wrist training: fewer samples than one batch");
  AdamSettings adam;
  adam.learning_rate = o.learning_rate;
  models::MlpTrainer trainer(ctx, models::MlpWeights::initial(kWristNetworkSizes, o.seed), o.batch, adam);
  std::vector<std::size_t> order(train.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(o.seed * 7919u + 1);
  const std::size_t steps_per_epoch = train.size() / o.batch;
  models::MatrixRF x(o.batch, 8), t(o.batch, 6);
  for (uint32_t epoch = 0; epoch < o.epochs; ++epoch) {
    // Fisher-Yates on the raw words: the same order for the same seed everywhere.
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
    // Cosine decay of the learning rate to a twentieth over the epochs.
    const double progress_of_run = o.epochs > 1 ? double(epoch) / double(o.epochs - 1) : 0.0;
    trainer.set_learning_rate(float(o.learning_rate * (0.05 + 0.95 * 0.5 * (1 + std::cos(M_PI * progress_of_run)))));
    double loss = 0;
    for (std::size_t s = 0; s < steps_per_epoch; ++s) {
      for (uint32_t b = 0; b < o.batch; ++b) {
        const WristSample& sample = train[order[s * o.batch + b]];
        x.row(b) = sample.input.transpose();
        t.row(b) = sample.target.transpose();
      }
      loss += trainer.step(x, t);
    }
    if (progress) progress(epoch + 1, o.epochs, loss / double(steps_per_epoch));
  }
  return trainer.weights();
}

WristEvaluation evaluate_wrist_network(WristNetwork& net, const std::vector<WristSample>& cases) {
  WristEvaluation e;
  e.cases = cases.size();
  if (cases.empty()) return e;
  std::vector<WristQuery> queries;
  for (const WristSample& s : cases) {
    const fit::ArmFitter& arms = net.arms();
    queries.push_back({s.body, s.camera, s.side, arms.wrist(s.body, s.camera, s.side) + s.shift});
  }
  const std::vector<BodyParams> moved = net.apply(queries);
  std::vector<double> before, network, optimiser;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const WristSample& s = cases[i];
    const fit::ArmFitter& arms = net.arms();
    const double reach = s.camera[0] * arms.arm_length(s.body, s.side);
    before.push_back(s.shift.norm() / reach);
    network.push_back((arms.wrist(moved[i], s.camera, s.side) - queries[i].target).norm() / reach);
    const BodyParams fitted = with_arm(s.body, s.side, s.fitted, hand_global(s.body, s.side));
    optimiser.push_back((arms.wrist(fitted, s.camera, s.side) - queries[i].target).norm() / reach);
    e.per_case.push_back({before.back(), network.back(), optimiser.back()});
    const ArmPose got = arm_of(moved[i], s.side);
    e.shoulder_angle_deg += angle_deg(rot(got.shoulder_global), rot(s.fitted.shoulder_global));
    e.elbow_angle_deg += angle_deg(rot(got.elbow_local), rot(s.fitted.elbow_local));
  }
  auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); };
  e.before_mean = mean(before), e.before_median = median(before);
  e.network_mean = mean(network), e.network_median = median(network);
  e.optimiser_mean = mean(optimiser), e.optimiser_median = median(optimiser);
  e.shoulder_angle_deg /= double(cases.size());
  e.elbow_angle_deg /= double(cases.size());
  return e;
}

}  // namespace vkm::host::integrate
