#include "ramppi/study/run_writer.hpp"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

#include "ramppi/sim/text_files.hpp"
#include "ramppi/sim/world.hpp"

namespace fs = std::filesystem;

namespace ramppi {

RunSummary run_to_folder(Controller& controller, const SimulationConfig& simulation,
                         const std::string& config_name, const fs::path& out, bool write_log,
                         const RunProgress& progress) {
  fs::create_directories(out);
  write_text(out / "world.json", world_json(*controller.config().world));
  const auto& dyn = *controller.config().dynamics.descriptor().dynamics;
  std::ofstream log;
  const fs::path log_path = out / "log.csv";
  if (write_log) {
    log.open(log_path);
    if (!log) throw std::runtime_error(fmt::format("cannot write {}", log_path.string()));
    log << "t," << dyn.state_names << ',' << dyn.control_names << ",in_obstacle,off_track,lap\n";
  }
  Simulator sim(controller, simulation);
  std::string line;
  RunSummary s = sim.run(
      [&](const StepRecord& r) {
        if (!write_log) return;
        line = fmt::format("{:.3f}", r.t);
        for (float v : r.x) line += fmt::format(",{:.6g}", v);
        for (float v : r.u) line += fmt::format(",{:.6g}", v);
        line += fmt::format(",{},{},{}\n", r.in_obstacle, r.off_track, r.lap);
        log << line;
      },
      progress);
  if (write_log) {
    log.close();
    if (!log) throw std::runtime_error(fmt::format("cannot write {}", log_path.string()));
  }
  write_text(out / "summary.json", summary_json(s, config_name));
  return s;
}

RunSummary run_config(const fs::path& config, const fs::path& out, const RunFiles& files,
                      const RunProgress& progress) {
  ControllerConfig cc = load_world_config(config);
  if (files.threads >= 0) cc.settings.threads = files.threads;
  if (files.cuda_device >= 0) cc.settings.cuda.device = files.cuda_device;
  SimulationConfig sc = load_simulation_config(config, cc);
  Controller controller(std::move(cc));
  return run_to_folder(controller, sc, config.string(), out, files.write_log, progress);
}

}  // namespace ramppi
