// `vkmocap export`: a finished run's per-track file (<stem>_tracks.npz) to
// animation files per person: glTF binary, BVH, and FBX through Blender.
// `vkmocap run --export` calls the same stage after its last frame.

#include <filesystem>
#include <iostream>

#include "host/animation/exporter.hpp"
#include "host/cli/commands.hpp"
#include "host/io/usage_error.hpp"
#include "smplx/model.hpp"

namespace vkm::cli {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string tracks, out, smplx_model = "data/smplx_default.npz", formats = "glb,bvh";
};

}  // namespace

int export_animation(const std::string& tracks_path, const std::string& smplx_model, const std::string& formats,
                     const std::string& out_dir) {
  host::animation::ExportRequest request;
  try {
    request.formats = host::animation::parse_formats(formats);
  } catch (const std::invalid_argument& e) {
    throw host::io::UsageError(std::string("--export: ") + e.what());
  }
  std::string stem = fs::path(tracks_path).filename().string();
  const std::string suffix = "_tracks.npz";
  if (stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0)
    stem.resize(stem.size() - suffix.size());
  else
    stem = fs::path(tracks_path).stem().string();
  request.stem = stem;
  request.out_dir = out_dir.empty() ? fs::path(tracks_path).parent_path().string() : out_dir;
  if (request.out_dir.empty()) request.out_dir = ".";
  host::io::make_output_folder(request.out_dir);
  const host::animation::TracksFile tracks = host::animation::read_tracks(tracks_path);
  const smplx::Model model = smplx::load_model(smplx_model);
  const host::animation::ExportReport report = host::animation::export_tracks(model, tracks, request);
  for (const std::string& note : report.notes) std::cerr << "export: " << note << "\n";
  for (const std::string& path : report.written) std::cout << "wrote " << path << "\n";
  return kOk;
}

Command add_export_command(CLI::App& app, const GlobalOptions&) {
  CLI::App* sub = app.add_subcommand(
      "export", "animation files from a run's per-track file: per person, glTF binary (.glb: skinned mesh, skeleton, "
                "animation), BVH, and FBX (through Blender, where installed)");
  auto a = std::make_shared<ExportArgs>();
  sub->add_option("tracks", a->tracks, "the run's <stem>_tracks.npz")->required();
  sub->add_option("--format", a->formats, "glb, bvh and/or fbx, comma-separated (default glb,bvh)");
  sub->add_option("--smplx", a->smplx_model, "the SMPL-X model the run used")->default_val("data/smplx_default.npz");
  sub->add_option("--out", a->out, "output folder (default: the tracks file's folder)");
  return {sub, [a]() { return export_animation(a->tracks, a->smplx_model, a->formats, a->out); }};
}

}  // namespace vkm::cli
