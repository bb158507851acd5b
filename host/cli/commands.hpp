#pragma once
// The `vkmocap` subcommands. Each registers its options on the CLI11 app and
// runs when selected; exit codes are those below.
#include <CLI/CLI.hpp>

#include <functional>
#include <optional>

namespace vkm::host::io {
class FrameSource;
}

namespace vkm::cli {

enum ExitCode : int {
  kOk = 0,
  kRuntimeError = 1,  // bad input file, no Vulkan device, ...
  kUsageError = 2,    // bad command line (CLI11's own code for parse errors)
  kCheckFailed = 3,   // a self-check computed a wrong result
};

struct GlobalOptions {
  std::optional<std::size_t> device;  // --device N
  bool validation = false;            // --validation
};

struct Command {
  CLI::App* app;             // the subcommand, to know whether it was chosen
  std::function<int()> run;  // runs it; returns an ExitCode
};

Command add_devices_command(CLI::App& app, const GlobalOptions& global);
Command add_selfcheck_command(CLI::App& app, const GlobalOptions& global);
Command add_smplx_command(CLI::App& app, const GlobalOptions& global);
Command add_regress_command(CLI::App& app, const GlobalOptions& global);
Command add_inspect_command(CLI::App& app, const GlobalOptions& global);
Command add_run_command(CLI::App& app, const GlobalOptions& global);
Command add_infer_command(CLI::App& app, const GlobalOptions& global);
Command add_detect_command(CLI::App& app, const GlobalOptions& global);
Command add_wrist_command(CLI::App& app, const GlobalOptions& global);
Command add_export_command(CLI::App& app, const GlobalOptions& global);
Command add_batch_command(CLI::App& app, const GlobalOptions& global);
Command add_warmup_command(CLI::App& app, const GlobalOptions& global);

// The export stage over a per-track file (`vkmocap export`, `run --export`):
// `formats` as "glb,bvh,fbx"; `out_dir` empty: beside the tracks file.
int export_animation(const std::string& tracks_path, const std::string& smplx_model, const std::string& formats,
                     const std::string& out_dir);

// The exit code of a command that read `frames` frames from `source`: 128 +
// the signal after an interrupt (InterruptGuard); 0 only when every requested
// frame was processed; otherwise 1 with a message naming the input (nothing
// decodable, skipped frames, an input that ended early).
int finish_status(const host::io::FrameSource& source, int frames);

// `vkmocap inspect` on a .tflite file: inputs, outputs, operator counts.
int inspect_tflite(const std::string& path);

}  // namespace vkm::cli
