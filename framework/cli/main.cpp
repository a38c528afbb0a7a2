// ramppi: assemble MPPI / RA-MPPI controllers from TOML configs and plugins, and run them.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <exception>

#include "commands.hpp"
#include "ramppi/error.hpp"

int main(int argc, char** argv) {
  using namespace ramppi::cli;
  CLI::App app{"ramppi: risk-aware MPPI controllers assembled at run time from plugins"};
  app.require_subcommand(1);
  app.set_version_flag("--version", RAMPPI_CLI_VERSION);

  std::vector<std::string> dirs;
  std::string only;
  auto* plugins = app.add_subcommand("plugins", "List every plugin found, with its parameters");
  plugins->add_option("--path", dirs, "Extra plugin folders to search first");
  plugins->add_option("name", only, "Show only this plugin");

  std::string vconfig;
  auto* validate = app.add_subcommand("validate", "Check a config without running it");
  validate->add_option("config", vconfig, "Controller config (TOML)")->required();

  RunOptions ro;
  auto* run = app.add_subcommand("run", "Closed loop against the simulated plant: summary.json + log.csv");
  run->add_option("config", ro.config, "Controller config (TOML)")->required();
  run->add_option("--out", ro.out, "Output folder")->required();
  run->add_option("--backend", ro.backend, "Override controller.backend (cpu, cuda)");
  run->add_option("--duration", ro.duration_s, "Override run.duration_s");
  run->add_option("--laps", ro.laps, "Override run.laps");
  run->add_flag("--quiet", ro.quiet, "No progress bar");

  BenchOptions bo;
  auto* bench = app.add_subcommand("bench", "Time controller iterations: median and spread");
  bench->add_option("config", bo.config, "Controller config (TOML)")->required();
  bench->add_option("--backend", bo.backend, "Override controller.backend (cpu, cuda)");
  bench->add_option("--iterations", bo.iterations, "Timed iterations")->check(CLI::PositiveNumber);
  bench->add_option("--warmup", bo.warmup, "Untimed iterations first")->check(CLI::NonNegativeNumber);
  bench->add_option("--samples", bo.samples, "Override controller.samples (M)");
  bench->add_option("--rollouts", bo.rollouts, "Override controller.rollouts (N)");
  bench->add_option("--json", bo.json, "Also write the figures to this JSON file");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*plugins) return cmd_plugins(dirs, only);
    if (*validate) return cmd_validate(vconfig);
    if (*run) return cmd_run(ro);
    if (*bench) return cmd_bench(bo);
  } catch (const ramppi::ConfigError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const ramppi::PluginError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 3;
  } catch (const ramppi::BackendError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return 0;
}
