// The MLP on the device against an Eigen forward pass (awkward batch sizes),
// and one training step's gradients against back-propagation in Eigen; the
// weights file round trip and its errors.
#include <gtest/gtest.h>

#include <filesystem>

#include "compute/error.hpp"
#include "models/formats/npz.hpp"
#include "models/mlp.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::models {
namespace {

const std::vector<uint32_t> kWristSizes = {8, 128, 256, 512, 256, 128, 6};

MatrixRF random_rows(Eigen::Index rows, Eigen::Index cols, uint32_t seed) {
  const std::vector<float> v = test::random_floats(std::size_t(rows * cols), seed);
  return Eigen::Map<const MatrixRF>(v.data(), rows, cols);
}

class MlpTest : public test::VulkanTest {};

TEST_F(MlpTest, DeviceForwardMatchesEigenOnAwkwardBatches) {
  MlpWeights w = MlpWeights::initial(kWristSizes, 3);
  for (std::size_t l = 0; l < w.layers(); ++l) w.bias[l] = Eigen::VectorXf::Random(w.bias[l].size()) * 0.1f;
  Mlp mlp(ctx(), w);
  for (Eigen::Index batch : {1, 3, 16, 33, 2, 130}) {
    const MatrixRF x = random_rows(batch, 8, uint32_t(batch));
    const MatrixRF got = mlp.run(x), want = mlp_forward_cpu(w, x);
    ASSERT_EQ(got.rows(), batch);
    EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-4f * (1 + want.cwiseAbs().maxCoeff())) << "batch " << batch;
  }
  EXPECT_EQ(mlp.run(MatrixRF(0, 8)).rows(), 0);
  EXPECT_THROW(mlp.run(MatrixRF(2, 7)), Error);
}

// Back-propagation of the mean squared error in Eigen (double).
MlpWeights eigen_gradients(const MlpWeights& w, const MatrixRF& x, const MatrixRF& t) {
  std::vector<Eigen::MatrixXd> a{x.transpose().cast<double>()};  // [in][B]
  for (std::size_t l = 0; l < w.layers(); ++l) {
    Eigen::MatrixXd z = (w.weight[l].cast<double>() * a.back()).colwise() + w.bias[l].cast<double>();
    a.push_back(l + 1 < w.layers() ? Eigen::MatrixXd(z.cwiseMax(0.0)) : z);
  }
  Eigen::MatrixXd g = 2.0 * (a.back() - t.transpose().cast<double>()) / double(t.size());
  MlpWeights out = w;
  for (std::size_t l = w.layers(); l-- > 0;) {
    out.weight[l] = (g * a[l].transpose()).cast<float>();
    out.bias[l] = g.rowwise().sum().cast<float>();
    if (l == 0) break;
    g = (w.weight[l].cast<double>().transpose() * g).cwiseProduct((a[l].array() > 0).cast<double>().matrix());
  }
  return out;
}

TEST_F(MlpTest, TrainingStepGradientsMatchEigenAndTheLossFalls) {
  MlpWeights w = MlpWeights::initial(kWristSizes, 5);
  const uint32_t batch = 36;
  const MatrixRF x = random_rows(batch, 8, 11), t = random_rows(batch, 6, 12);
  MlpTrainer trainer(ctx(), w, batch);
  const float first = trainer.step(x, t);
  const MlpWeights got = trainer.gradients(), want = eigen_gradients(w, x, t);
  for (std::size_t l = 0; l < w.layers(); ++l) {
    const float scale = 1e-3f * (1 + want.weight[l].cwiseAbs().maxCoeff());
    EXPECT_LT((got.weight[l] - want.weight[l]).cwiseAbs().maxCoeff(), scale) << "layer " << l;
    EXPECT_LT((got.bias[l] - want.bias[l]).cwiseAbs().maxCoeff(), 1e-3f * (1 + want.bias[l].cwiseAbs().maxCoeff()))
        << "layer " << l;
  }
  // The loss the step reports is the loss of the weights before it.
  EXPECT_NEAR(first, (mlp_forward_cpu(w, x) - t).squaredNorm() / float(t.size()), 1e-4f * (1 + first));
  // The first Adam step moves each weight by about the learning rate against its gradient's sign.
  const MlpWeights after = trainer.weights();
  const float lr = AdamSettings{}.learning_rate;
  for (Eigen::Index i = 0; i < 64; ++i) {
    const float g = want.weight[2].data()[i];
    if (std::abs(g) < 1e-5f) continue;
    EXPECT_NEAR(after.weight[2].data()[i], w.weight[2].data()[i] - lr * (g > 0 ? 1.f : -1.f), 1e-4f) << i;
  }
  float last = first;
  for (int k = 0; k < 60; ++k) last = trainer.step(x, t);
  EXPECT_LT(last, 0.5f * first);
  EXPECT_THROW(MlpTrainer(ctx(), w, 6), Error);
  EXPECT_THROW(trainer.step(x.topRows(4), t.topRows(4)), Error);
}

TEST_F(MlpTest, WeightsFileRoundTripAndNamedErrors) {
  const MlpWeights w = MlpWeights::initial({8, 12, 6}, 9);
  const std::string path = (std::filesystem::temp_directory_path() / "vkmocap_mlp.npz").string();
  w.save(path);
  const MlpWeights r = MlpWeights::load(path);
  ASSERT_EQ(r.layers(), 2u);
  EXPECT_EQ(r.weight[1], w.weight[1]);
  EXPECT_EQ(MlpWeights::initial({8, 12, 6}, 9).weight[0], w.weight[0]);  // the seed decides
  // A second layer that does not take the first one's outputs.
  formats::write_npz(path, {{"layer0.weight", {{4, 8}, std::vector<double>(32, 0.0), true}},
                            {"layer0.bias", {{4}, std::vector<double>(4, 0.0), true}},
                            {"layer1.weight", {{6, 5}, std::vector<double>(30, 0.0), true}},
                            {"layer1.bias", {{6}, std::vector<double>(6, 0.0), true}}});
  try {
    MlpWeights::load(path);
    FAIL();
  } catch (const formats::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("layer1.weight"), std::string::npos) << e.what();
  }
  formats::write_npz(path, {{"x", {{1}, {0.0}, true}}});
  EXPECT_THROW(MlpWeights::load(path), formats::FormatError);
}

}  // namespace
}  // namespace vkm::models
