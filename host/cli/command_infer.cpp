// `vkmocap infer`: one TFLite model on tensors from an .npz, fed by their
// TFLite input names, every output written by its TFLite output name (the
// format of the golden MediaPipe files). Also the .tflite side of `inspect`.
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>

#include "compute/context.hpp"
#include "compute/gemm.hpp"
#include "compute/sequence.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"
#include "host/cli/kernel_times.hpp"
#include "models/formats/npz.hpp"
#include "models/tflite/network.hpp"

namespace vkm::cli {
namespace {

std::string shape_text(const std::vector<int32_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + ")";
}

struct InferArgs {
  std::string model, input, out;
  int repeat = 0;
  std::vector<std::size_t> outputs;  // graph output indices to compute (empty: all)
};

int run_infer(const GlobalOptions& global, const InferArgs& a) {
  formats::tflite::Model model = formats::tflite::read_tflite(a.model);
  formats::NpzFile arrays = formats::read_npz(a.input);
  std::vector<std::vector<float>> inputs;
  for (int32_t t : model.inputs) {
    const formats::tflite::TensorInfo& info = model.tensor(t);
    auto it = arrays.find(info.name);
    if (it == arrays.end()) throw formats::FormatError(a.input + ": no array named '" + info.name + "' (the model's input)");
    if (it->second.size() != info.elements())
      throw formats::FormatError(a.input + ": array '" + info.name + "' has " + std::to_string(it->second.size()) +
                            " values, the model's input " + shape_text(info.shape) + " needs " + std::to_string(info.elements()));
    inputs.emplace_back(it->second.values.begin(), it->second.values.end());
  }
  Context ctx(context_options(global));
  Gemm gemm(ctx);
  models::tflite::Network network(ctx, gemm, std::move(model), a.outputs);
  std::vector<std::vector<float>> outputs = network.run(inputs);
  if (a.repeat > 0) {  // timing: the first call above warmed the pipelines up
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < a.repeat; ++i) network.run(inputs);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / a.repeat;
    std::cout << std::fixed << std::setprecision(1) << network.model().path << ": " << ms << " ms per call, "
              << network.macs() / 1e6 << " M multiply-accumulates, " << network.macs() * 2 / (ms * 1e6) << " GFLOP/s\n";
    print_kernel_times(std::cout, network.sequence());  // VKMOCAP_PROFILE=1: the last call
  }
  std::map<std::string, formats::NpzEntry> out;
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (!a.outputs.empty() && std::find(a.outputs.begin(), a.outputs.end(), i) == a.outputs.end()) continue;
    const formats::tflite::TensorInfo& info = network.model().tensor(network.model().outputs[i]);
    formats::NpzEntry e;
    for (int32_t d : info.shape) e.shape.push_back(std::size_t(d));
    e.values.assign(outputs[i].begin(), outputs[i].end());
    e.as_float32 = true;
    out[info.name] = std::move(e);
  }
  formats::write_npz(a.out, out);
  std::cout << "wrote " << a.out << " (" << out.size() << " outputs)\n";
  return kOk;
}

}  // namespace

Command add_infer_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("infer", "run one TFLite model on tensors from an .npz (by input name)");
  auto a = std::make_shared<InferArgs>();
  sub->add_option("--model", a->model, ".tflite model")->required()->check(CLI::ExistingFile);
  sub->add_option("--input", a->input, ".npz with one array per model input, named as in the model")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "output .npz: every model output under its TFLite name")->required();
  sub->add_option("--repeat", a->repeat, "run N more times and print the mean latency");
  sub->add_option("--outputs", a->outputs,
                  "compute and write only these outputs (indices in the graph's order, as `inspect` lists them; "
                  "operators no such output needs are skipped)")
      ->delimiter(',');
  return {sub, [&global, a]() { return run_infer(global, *a); }};
}

int inspect_tflite(const std::string& path) {
  formats::tflite::Model m = formats::tflite::read_tflite(path);
  for (int32_t i : m.inputs) std::cout << "input  " << std::left << std::setw(24) << m.tensor(i).name << shape_text(m.tensor(i).shape) << "\n";
  for (int32_t i : m.outputs) std::cout << "output " << std::left << std::setw(24) << m.tensor(i).name << shape_text(m.tensor(i).shape) << "\n";
  std::map<std::string, int> counts;
  for (const formats::tflite::Operator& op : m.operators) ++counts[formats::tflite::op_name(int32_t(op.code))];
  for (const auto& [name, n] : counts) std::cout << std::setw(20) << name << " " << n << "\n";
  std::cout << m.operators.size() << " operators, " << m.tensors.size() << " tensors\n";
  return kOk;
}

}  // namespace vkm::cli
