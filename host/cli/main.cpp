// vkmocap: monocular whole-body motion capture on Vulkan.
#include <cstdlib>
#include <exception>
#include <string>
#include <iostream>
#include <vector>

#include "compute/error.hpp"
#include "compute/instance.hpp"
#include "models/formats/npz.hpp"
#include "host/cli/commands.hpp"
#include "host/io/usage_error.hpp"

int main(int argc, char** argv) {
  using namespace vkm::cli;
  CLI::App app{"vkmocap: whole-body 3D motion capture (SMPL-X) from images and video, on any Vulkan device"};
  app.require_subcommand(1);
  GlobalOptions global;
  app.add_option("--device", global.device, "Vulkan device index (see `vkmocap devices`); also VKMOCAP_DEVICE")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--validation", global.validation, "enable the Khronos validation layer");

  std::vector<Command> commands = {
      add_devices_command(app, global),
      add_selfcheck_command(app, global),
      add_smplx_command(app, global),
      add_regress_command(app, global),
      add_inspect_command(app, global),
      add_run_command(app, global),
      add_infer_command(app, global),
      add_detect_command(app, global),
      add_wrist_command(app, global),
      add_export_command(app, global),
      add_batch_command(app, global),
      add_warmup_command(app, global),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a bad command line is a usage
    // error (exit 2) whatever CLI11's own code for it (106 for a missing
    // option), and --help is a success.
    const int cli_code = app.exit(e);
    return cli_code == 0 ? kOk : kUsageError;
  }
  try {
    for (const Command& command : commands)
      if (command.app->parsed()) {
        const int code = command.run();
        // Under VKMOCAP_VALIDATION=require any validation message fails the run (tests rely on it).
        const char* validation = std::getenv("VKMOCAP_VALIDATION");
        if (code == kOk && validation && std::string(validation) == "require" && vkm::validation_message_count() > 0) {
          std::cerr << "vkmocap: failing: " << vkm::validation_message_count() << " Vulkan validation message(s)\n";
          return kCheckFailed;
        }
        return code;
      }
  } catch (const vkm::host::io::UsageError& e) {
    std::cerr << "vkmocap: error: " << e.what() << "\n";
    return kUsageError;
  } catch (const std::exception& e) {
    std::cerr << "vkmocap: error: " << e.what() << "\n";
    return kRuntimeError;
  }
  return kUsageError;
}
