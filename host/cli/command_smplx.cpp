// `vkmocap smplx eval`: runs the SMPL-X forward pass on a case file (inputs
// under the smplx package's names, options as JSON) and writes vertices and
// joints to an .npz. `vkmocap smplx obj`: writes the posed mesh as OBJ.
#include <fstream>
#include <iostream>

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "models/formats/npz.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"
#include "smplx/forward.hpp"
#include "smplx/model.hpp"
#include "smplx/params_file.hpp"
#include "smplx/vulkan_forward.hpp"
#include "smplx/default_model.hpp"
#include "host/io/mesh_writer.hpp"
#include "host/render/mesh_preview.hpp"

#include <opencv2/imgcodecs.hpp>

namespace vkm::cli {
namespace {

struct SmplxArgs {
  std::string model, params, out, backend = "cpu";
  bool demo_pose = false;
};

// A pose that shows the joints at work: a step, a wave, a fist, an open jaw.
void apply_demo_pose(smplx::CaseFile& c) {
  c.options.use_pca = false;
  c.params.left_hand_pose = smplx::RowMatrix<double>::Zero(c.params.batch(), 45);
  c.params.right_hand_pose = smplx::RowMatrix<double>::Zero(c.params.batch(), 45);
  auto set = [&](int joint, double x, double y, double z) {
    c.params.body_pose.block<1, 3>(0, 3 * (joint - 1)) << x, y, z;
  };
  set(smplx::kLeftShoulder, 0, 0, -1.2);
  set(smplx::kLeftElbow, 0, -1.5, 0);
  set(smplx::kRightShoulder, 0, 0.2, -0.6);
  set(smplx::kRightElbow, 0, 1.3, 0);
  set(smplx::kLeftHip, -0.7, 0, 0.05);
  set(smplx::kLeftKnee, 1.2, 0, 0);
  set(smplx::kRightHip, 0.25, 0, -0.05);
  set(smplx::kSpine2, 0.05, 0.15, 0);
  set(smplx::kNeck, 0.1, 0.25, 0);
  for (int i = 2; i < 45; i += 3) c.params.left_hand_pose(0, i) = -1.1;  // fist
  c.params.jaw_pose(0, 0) = 0.2;
  if (c.params.expression.cols() > 1) c.params.expression(0, 1) = 1.5;  // smile, where the model has it
}

template <class S>
formats::NpzEntry stack(const std::vector<smplx::RowMatrix<S>>& mats) {
  formats::NpzEntry e;
  e.shape = {mats.size(), mats.empty() ? 0 : std::size_t(mats[0].rows()), 3};
  for (const auto& m : mats) e.values.insert(e.values.end(), m.data(), m.data() + m.size());
  return e;
}

// Evaluates on the chosen backend; results in double for writing.
std::pair<std::vector<smplx::RowMatrix<double>>, std::vector<smplx::RowMatrix<double>>> evaluate(
    const GlobalOptions& global, const SmplxArgs& args, const smplx::Model& model, const smplx::CaseFile& c) {
  std::vector<smplx::RowMatrix<double>> verts, joints;
  if (args.backend == "cpu") {
    smplx::Output<double> out = smplx::forward(model, c.params, c.options);
    return {out.vertices, out.joints};
  }
  Context ctx(context_options(global));
  smplx::ModelData<float> model_f = model.cast<float>();
  smplx::VulkanForward vulkan(ctx, model_f, c.options);
  smplx::Output<float> out = vulkan.forward(c.params.cast<float>());
  for (auto& v : out.vertices) verts.push_back(v.cast<double>());
  for (auto& j : out.joints) joints.push_back(j.cast<double>());
  return {verts, joints};
}

smplx::CaseFile load_inputs(const SmplxArgs& args, const smplx::Model& model) {
  if (!args.params.empty()) return smplx::read_case_file(args.params);
  smplx::CaseFile c;  // no parameters: the rest pose
  c.params = smplx::Params<double>::zeros(1, model.num_betas(), model.num_expression(), c.options.num_pca_comps);
  return c;
}

}  // namespace

Command add_smplx_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("smplx", "SMPL-X body model tools");
  sub->require_subcommand(1);
  auto args = std::make_shared<SmplxArgs>();
  auto add_common = [&](CLI::App* c) {
    c->add_option("--model", args->model, "SMPL-X model .npz (official or `vkmocap smplx make-default`)")
        ->required()
        ->check(CLI::ExistingFile);
    c->add_option("--params", args->params, "case file .npz: inputs by the smplx package's names, options JSON");
    c->add_option("--out", args->out, "output file")->required();
    c->add_option("--backend", args->backend, "cpu (double, reference) or vulkan (float)")
        ->check(CLI::IsMember({"cpu", "vulkan"}));
  };
  CLI::App* eval = sub->add_subcommand("eval", "evaluate the model; writes vertices (B,V,3) and joints (B,J,3)");
  add_common(eval);
  CLI::App* obj = sub->add_subcommand("obj", "write the posed mesh of the first body as Wavefront OBJ");
  add_common(obj);
  CLI::App* png = sub->add_subcommand("render", "draw the posed mesh of the first body (front and side) as PNG");
  add_common(png);
  png->add_flag("--demo-pose", args->demo_pose, "pose the body to show its joints (step, wave, fist, jaw)");
  CLI::App* make_default = sub->add_subcommand(
      "make-default", "write vkmocap's generated SMPL-X-layout body model (deterministic) to --out");
  auto default_out = std::make_shared<std::string>();
  make_default->add_option("--out", *default_out, "output .npz")->required();
  make_default->callback([default_out]() {
    smplx::save_model(smplx::make_default_model(), *default_out);
    std::cout << "wrote " << *default_out << "\n";
  });

  return {sub, [&global, args, eval, obj, png, make_default]() {
    if (make_default->parsed()) return int(kOk);  // done in its callback
    smplx::CaseFile probe = args->params.empty() ? smplx::CaseFile{} : smplx::read_case_file(args->params);
    smplx::Model model = smplx::load_model(args->model, {probe.num_betas, probe.num_expression});
    smplx::CaseFile c = load_inputs(*args, model);
    if (args->demo_pose) apply_demo_pose(c);
    auto [verts, joints] = evaluate(global, *args, model, c);
    if (eval->parsed()) {
      formats::write_npz(args->out, {{"vertices", stack(verts)}, {"joints", stack(joints)}});
      std::cout << "wrote " << args->out << ": vertices (" << verts.size() << ", " << model.num_vertices
                << ", 3), joints (" << joints.size() << ", " << joints[0].rows() << ", 3)\n";
    } else if (obj->parsed()) {
      host::io::write_obj(args->out, verts[0], model.faces, "SMPL-X mesh written by vkmocap");
      std::cout << "wrote " << args->out << "\n";
    } else if (png->parsed()) {
      cv::Mat front = host::render::mesh_preview(verts[0], model.faces, 400, 600, 0);
      cv::Mat side = host::render::mesh_preview(verts[0], model.faces, 400, 600, 90);
      cv::Mat both;
      cv::hconcat(front, side, both);
      if (!cv::imwrite(args->out, both)) throw Error("cannot write " + args->out);
      std::cout << "wrote " << args->out << "\n";
    }
    return int(kOk);
  }};
}

}  // namespace vkm::cli
