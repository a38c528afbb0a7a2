// libFuzzer target over the input loaders (issue 20): a controller config with [world],
// [plant] and [run] (load_world_config + load_simulation_config), a track file (load_track)
// and a study file (load_study + make_points), chosen by what the input holds ("[study]",
// "[track]", else a config). The input is written to a scratch folder that links every entry
// of configs/, so relative paths in the seeds (tracks/paper.toml, ../ra_mppi_race.toml) resolve
// (the tracks there at cell_m = spacing_m = 0.1 m, so that a config loads in milliseconds).
//
// A rejection must be a ConfigError or PluginError; anything else that escapes (another
// exception, a signal, a sanitizer report, a timeout, memory past the limit) is a finding.
// With RAMPPI_FUZZ_LENIENT=1 other std::exceptions are tolerated (crashes only).
// Run by tools/fuzz.sh; build with -DRAMPPI_FUZZ=ON and clang (-fsanitize=fuzzer).
#include <fmt/format.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "../../framework/study/src/study_model.hpp"
#include "ramppi/error.hpp"
#include "ramppi/sim/simulator.hpp"
#include "ramppi/sim/track.hpp"
#include "ramppi/sim/world.hpp"

namespace fs = std::filesystem;

namespace {

struct Scratch {
  fs::path dir;
  Scratch() {
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    dir = base / fmt::format("ramppi-fuzz-{}", getpid());
    fs::remove_all(dir);
    fs::create_directories(dir / "fuzz_studies");  // beside configs/studies, one level down
    for (const auto& e : fs::directory_iterator(RAMPPI_SOURCE_DIR "/configs")) {
      if (e.path().filename() != "tracks") {
        fs::create_symlink(e.path(), dir / e.path().filename());
        continue;
      }
      // The configs' tracks at a coarse resolution: a track at 1 cm takes seconds to build
      // under the sanitizers, which would leave the fuzzer no time for the config itself.
      fs::create_directories(dir / "tracks");
      for (const auto& t : fs::directory_iterator(e.path())) {
        std::ifstream in(t.path());
        std::ofstream out(dir / "tracks" / t.path().filename());
        for (std::string line; std::getline(in, line);) {
          if (line.rfind("cell_m", 0) == 0 || line.rfind("spacing_m", 0) == 0) continue;
          out << line << "\n";
          if (line.rfind("[track]", 0) == 0) out << "cell_m = 0.1\nspacing_m = 0.1\n";
        }
      }
    }
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const Scratch& scratch() {
  static Scratch s;
  return s;
}

void write(const fs::path& f, const uint8_t* data, size_t size) {
  std::ofstream out(f, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

void load(std::string_view text, const uint8_t* data, size_t size) {
  const fs::path& d = scratch().dir;
  if (text.find("[study]") != std::string_view::npos) {
    const fs::path f = d / "fuzz_studies" / "fuzz_study.toml";
    write(f, data, size);
    ramppi::StudyOptions o;
    o.file = f;
    o.out = d / "out";
    ramppi::detail::Study st = ramppi::detail::load_study(o);
    (void)ramppi::detail::make_points(st);
  } else if (text.find("[track]") != std::string_view::npos) {
    const fs::path f = d / "fuzz_track.toml";
    write(f, data, size);
    (void)ramppi::load_track(f);
  } else {
    const fs::path f = d / "fuzz_config.toml";
    write(f, data, size);
    ramppi::ControllerConfig cc = ramppi::load_world_config(f);
    (void)ramppi::load_simulation_config(f, cc);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool lenient = [] {
    const char* e = std::getenv("RAMPPI_FUZZ_LENIENT");
    return e && *e == '1';
  }();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    load(text, data, size);
  } catch (const ramppi::ConfigError&) {
  } catch (const ramppi::PluginError&) {
  } catch (const std::exception& e) {
    if (lenient) return 0;
    std::fprintf(stderr, "fuzz_loaders: a rejection that is not a ConfigError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
