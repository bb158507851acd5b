// `vkmocap selfcheck`: runs the GEMM kernel on the chosen device against a
// CPU reference, including sizes that are not multiples of the tiles, and
// reports its speed. Exit code 3 when a result is wrong.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <random>
#include <vector>

#include "compute/context.hpp"
#include "compute/gemm.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"

namespace vkm::cli {
namespace {

struct CheckResult {
  double max_relative_error = 0;
  double gflops = 0;
};

CheckResult check_gemm(Context& ctx, const Gemm& gemm, uint32_t M, uint32_t N, uint32_t K) {
  std::mt19937 rng(M * 7919u + N * 31u + K);
  std::uniform_real_distribution<float> dist(-1.f, 1.f);
  std::vector<float> a(size_t(M) * K), b(size_t(K) * N), bias(N);
  for (float& v : a) v = dist(rng);
  for (float& v : b) v = dist(rng);
  for (float& v : bias) v = dist(rng);
  Tensor ta = Tensor::from<float>(ctx, a), tb = Tensor::from<float>(ctx, b), tbias = Tensor::from<float>(ctx, bias);
  Tensor tc = Tensor::of<float>(ctx, size_t(M) * N);
  Sequence seq(ctx);
  gemm.record(seq, ta, tb, &tbias, tc, {M, N, K}, BiasMode::per_column, Activation::relu);
  seq.submit();  // first run includes pipeline creation; time the second
  auto t0 = std::chrono::steady_clock::now();
  seq.submit();
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<float> c = tc.download<float>();

  CheckResult result;
  result.gflops = 2.0 * M * N * K / seconds * 1e-9;
  for (uint32_t m = 0; m < M; ++m)
    for (uint32_t n = 0; n < N; ++n) {
      double sum = bias[n], magnitude = std::fabs(bias[n]);
      for (uint32_t k = 0; k < K; ++k) {
        sum += double(a[size_t(m) * K + k]) * b[size_t(k) * N + n];
        magnitude += std::fabs(double(a[size_t(m) * K + k]) * b[size_t(k) * N + n]);
      }
      double expected = std::max(sum, 0.0);
      double error = std::fabs(c[size_t(m) * N + n] - expected) / std::max(magnitude, 1e-6);
      result.max_relative_error = std::max(result.max_relative_error, error);
    }
  return result;
}

}  // namespace

Command add_selfcheck_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("selfcheck", "check the GEMM kernel on the chosen device against the CPU");
  return {sub, [&global]() {
    Context ctx(context_options(global));
    Gemm gemm(ctx);
    std::cout << "device: " << ctx.device().info().name << ", GEMM variant " << gemm.variant().describe() << "\n";
    const uint32_t shapes[][3] = {{1, 1, 1}, {37, 61, 29}, {100, 257, 63}, {256, 256, 256}, {512, 512, 512}};
    bool ok = true;
    for (const auto& s : shapes) {
      CheckResult r = check_gemm(ctx, gemm, s[0], s[1], s[2]);
      bool pass = r.max_relative_error < 1e-5;
      ok = ok && pass;
      std::cout << "  GEMM " << std::setw(4) << s[0] << " x " << std::setw(4) << s[1] << " x " << std::setw(4)
                << s[2] << ": max relative error " << std::scientific << std::setprecision(2)
                << r.max_relative_error << std::defaultfloat << ", " << std::fixed << std::setprecision(2)
                << r.gflops << " GFLOP/s " << (pass ? "ok" : "WRONG") << std::defaultfloat << "\n";
    }
    std::cout << (ok ? "selfcheck passed\n" : "selfcheck FAILED\n");
    return ok ? int(kOk) : int(kCheckFailed);
  }};
}

}  // namespace vkm::cli
