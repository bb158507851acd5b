// `vkmocap smplx eval`: runs the SMPL-X forward pass on a case file (inputs
// under the smplx package's names, options as JSON) and writes vertices and
// joints to an .npz. `vkmocap smplx obj`: writes the posed mesh as OBJ.
#include <fstream>
#include <iostream>

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "models/npz.hpp"
#include "host/commands.hpp"
#include "host/context_options.hpp"
#include "smplx/forward.hpp"
#include "smplx/model.hpp"
#include "smplx/params_file.hpp"
#include "smplx/vulkan_forward.hpp"

namespace vkm::cli {
namespace {

struct SmplxArgs {
  std::string model, params, out, backend = "cpu";
};

smplx::Params<float> to_float(const smplx::Params<double>& d) {
  smplx::Params<float> p;
  p.betas = d.betas.cast<float>();
  p.expression = d.expression.cast<float>();
  p.global_orient = d.global_orient.cast<float>();
  p.body_pose = d.body_pose.cast<float>();
  p.left_hand_pose = d.left_hand_pose.cast<float>();
  p.right_hand_pose = d.right_hand_pose.cast<float>();
  p.jaw_pose = d.jaw_pose.cast<float>();
  p.leye_pose = d.leye_pose.cast<float>();
  p.reye_pose = d.reye_pose.cast<float>();
  p.transl = d.transl.cast<float>();
  return p;
}

template <class S>
io::NpzEntry stack(const std::vector<smplx::RowMatrix<S>>& mats) {
  io::NpzEntry e;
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
  smplx::Output<float> out = vulkan.forward(to_float(c.params));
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

  return {sub, [&global, args, eval, obj]() {
    smplx::CaseFile probe = args->params.empty() ? smplx::CaseFile{} : smplx::read_case_file(args->params);
    smplx::Model model = smplx::load_model(args->model, {probe.num_betas, probe.num_expression});
    smplx::CaseFile c = load_inputs(*args, model);
    auto [verts, joints] = evaluate(global, *args, model, c);
    if (eval->parsed()) {
      io::write_npz(args->out, {{"vertices", stack(verts)}, {"joints", stack(joints)}});
      std::cout << "wrote " << args->out << ": vertices (" << verts.size() << ", " << model.num_vertices
                << ", 3), joints (" << joints.size() << ", " << joints[0].rows() << ", 3)\n";
    } else if (obj->parsed()) {
      std::ofstream out(args->out);
      if (!out) throw Error("cannot write " + args->out);
      out << "# SMPL-X mesh written by vkmocap\n";
      for (Eigen::Index v = 0; v < verts[0].rows(); ++v)
        out << "v " << verts[0](v, 0) << " " << verts[0](v, 1) << " " << verts[0](v, 2) << "\n";
      for (Eigen::Index f = 0; f < model.faces.rows(); ++f)
        out << "f " << model.faces(f, 0) + 1 << " " << model.faces(f, 1) + 1 << " " << model.faces(f, 2) + 1 << "\n";
      std::cout << "wrote " << args->out << "\n";
    }
    return int(kOk);
  }};
}

}  // namespace vkm::cli
