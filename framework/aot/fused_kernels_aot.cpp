// Build-time tool: the CPU backend's fused lane kernels of the shipped configs, compiled ahead
// of time, so that a controller of shipped plugins runs fused without a compiler at run time.
//
//   ramppi_fused_aot OUT_DIR COMPILER JOBS FILE...
//
// Each FILE is a controller config, or a study file (a [study] table): then every one of its
// points. Per config the lane kernels' source is generated as the CPU backend generates it
// (cpu_fused_source.cpp; the noise in the lanes where it can be), the sources deduplicated (the
// source holds the config's structure, not its values: one library per plugin set and layout),
// and each compiled for x86-64-v4 (AVX-512, 16 lanes) and x86-64-v3 (AVX2, 8 lanes) into
// OUT_DIR/fused-<hash of the source>-<level>.so, sealed (loadable_library.hpp). Then the
// precompiled prelude of run-time compiles for this machine (build_fused_prelude: the folder
// OUT_DIR/prelude-<key>). Files of earlier builds that are no longer wanted are removed.
#include <fmt/format.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "child_process.hpp"
#include "cpu_fused_jit.hpp"
#include "cpu_fused_source.hpp"
#include "loadable_library.hpp"
#include "ramppi/config_reader.hpp"
#include "ramppi/sim/world.hpp"
#include "study_model.hpp"

namespace fs = std::filesystem;
using namespace ramppi;

namespace {

bool is_study(const fs::path& file) {
  const toml::table t = detail::parse_toml_file(file.string());
  return t.contains("study");
}

struct Wanted {
  std::string from;      // the first config that gave it
  std::string fallback;  // the source with the noise drawn per batch, where this one has it in
                         // the lanes (compiled where this one does not compile)
};

void add_sources(const ControllerConfig& c, const std::string& what,
                 std::map<std::string, Wanted>& sources) {
  const detail::FusedCpuSource with = detail::generate_fused_cpu_source(c, true);
  const detail::FusedCpuSource without = detail::generate_fused_cpu_source(c, false);
  if (!with.why_not.empty() && !without.why_not.empty()) {
    std::cerr << "ramppi_fused_aot: " << what << ": not fused: " << without.why_not << "\n";
    return;
  }
  if (with.why_not.empty())
    sources.emplace(with.source, Wanted{what, with.source != without.source ? without.source : ""});
  else
    sources.emplace(without.source, Wanted{what, ""});
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: ramppi_fused_aot OUT_DIR COMPILER JOBS FILE...\n";
    return 2;
  }
  const fs::path out = argv[1];
  const std::string compiler = argv[2];
  const int jobs = std::max(1, std::atoi(argv[3]));
  std::map<std::string, Wanted> sources;
  try {
    for (int i = 4; i < argc; ++i) {
      const fs::path file = argv[i];
      if (is_study(file)) {
        StudyOptions o;
        o.file = file;
        const detail::Study st = detail::load_study(o);
        // Points that differ only in the world, the plant, the run or values load once: the
        // kernels' source has the structure of the controller only (loading a world, e.g. a
        // generated track, is the slow part).
        std::set<std::string> structures;
        for (const detail::Point& p : detail::make_points(st)) {
          toml::table t = detail::parse_toml(p.config_text, file.string());
          for (const char* k : {"world", "plant", "run"}) t.erase(k);
          std::ostringstream key;
          key << t;
          if (!structures.insert(key.str()).second) continue;
          const ControllerConfig c = parse_world_config(p.config_text,
                                                        file.string() + " point " + p.id,
                                                        st.base.parent_path());
          add_sources(c, file.string() + " point " + p.id, sources);
        }
      } else {
        add_sources(load_world_config(file), file.string(), sources);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "ramppi_fused_aot: " << e.what() << "\n";
    return 1;
  }
  fs::create_directories(out);
  struct Job {
    std::string source, level, name, from, fallback;
  };
  std::set<std::string> wanted;
  // Up to date: the same name is the same source (its hash), sealed and whole; or known not to
  // compile (its .nofuse marker: the run-time lookup then goes on to the fallback source).
  auto plan = [&](const std::string& source, const std::string& from, const std::string& fallback,
                  std::vector<Job>& todo) {
    for (const char* level : {"x86-64-v4", "x86-64-v3"}) {
      const std::string name = detail::built_in_kernel_name(source, level);
      wanted.insert(name);
      wanted.insert(name + ".sum");
      const std::string marker = name.substr(0, name.size() - 3) + ".nofuse";
      std::error_code ec;
      if (fs::exists(out / marker, ec)) {
        wanted.insert(marker);
        if (!fallback.empty()) {
          todo.push_back(
              {fallback, level, detail::built_in_kernel_name(fallback, level), from, ""});
          wanted.insert(todo.back().name);
          wanted.insert(todo.back().name + ".sum");
        }
        continue;
      }
      todo.push_back({source, level, name, from, fallback});
    }
  };
  std::vector<Job> todo;
  for (const auto& [source, w] : sources) plan(source, w.from, w.fallback, todo);
  std::cout << fmt::format("ramppi_fused_aot: {} configs' kernels in {} sources, into {}\n",
                           argc - 4, sources.size(), out.string());
  std::atomic<int> failed{0}, compiled{0};
  std::mutex m;
  std::vector<Job> second;        // the fallbacks of sources that do not compile
  std::set<std::string> started;  // one job per library name
  auto compile_all = [&](std::vector<Job>& list) {
    std::atomic<size_t> next{0};
    auto worker = [&] {
      for (size_t j; (j = next++) < list.size();) {
        const Job& job = list[j];
        {
          std::lock_guard<std::mutex> lock(m);
          if (!started.insert(job.name).second) continue;
        }
        try {
          detail::check_sealed_library(out / job.name);
          continue;  // up to date
        } catch (const std::exception&) {
        }
        const std::string stem = job.name.substr(0, job.name.size() - 3), cpp = stem + ".cpp";
        const fs::path tmp = out / ("tmp-" + job.name);
        std::error_code ec;
        fs::remove_all(tmp, ec);
        fs::create_directories(tmp);
        { std::ofstream(tmp / cpp) << job.source; }
        std::vector<std::string> args = {compiler, "-march=" + job.level};
        for (auto& w : detail::split_words(detail::built_in_compile_flags())) args.push_back(w);
        for (const std::string& a : {std::string("-o"), job.name, cpp}) args.push_back(a);
        const detail::ChildResult r = detail::run_child(args, 3600, 64 * 1024, tmp);
        ++compiled;
        if (!r.ok() && !job.fallback.empty()) {
          // The noise plugin's math does not compile in lanes: marked, and the source with the
          // noise drawn per batch compiled instead (as the backend does at run time).
          const size_t e = r.output.find("error:");
          const size_t b = e == std::string::npos ? 0 : r.output.rfind('\n', e) + 1;
          std::ofstream(out / (stem + ".nofuse"))
              << r.output.substr(b, r.output.find('\n', b) - b) << "\n";
          std::lock_guard<std::mutex> lock(m);
          wanted.insert(stem + ".nofuse");
          second.push_back({job.fallback, job.level,
                            detail::built_in_kernel_name(job.fallback, job.level), job.from, ""});
          wanted.insert(second.back().name);
          wanted.insert(second.back().name + ".sum");
          fs::remove_all(tmp, ec);
          continue;
        }
        std::string why = r.ok() ? detail::seal_library(tmp / job.name)
                                 : r.how_it_ended(3600) + ":\n" + r.output;
        if (why.empty()) {
          fs::rename(detail::seal_of(tmp / job.name), detail::seal_of(out / job.name), ec);
          if (!ec) fs::rename(tmp / job.name, out / job.name, ec);
          if (ec) why = ec.message();
        }
        if (!why.empty()) {
          std::cerr << fmt::format("ramppi_fused_aot: {} for {} ({}): {}\n", job.name, job.from,
                                   job.level, why);
          ++failed;
        } else {
          fs::remove_all(tmp, ec);
        }
      }
    };
    std::vector<std::thread> threads;
    for (int t = 0; t < jobs; ++t) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
  };
  compile_all(todo);
  compile_all(second);
  // The precompiled prelude of a run-time compile (a third-party plugin's kernels), for this
  // machine's default compiler and CPU: not needed by the kernels above; where it cannot be
  // built (not GCC, no g++ on PATH) a note, and run-time compiles build their own in the cache.
  std::string prelude;
  if (!sources.empty()) {
    const detail::BuiltPrelude p = detail::build_fused_prelude(sources.begin()->first, out);
    if (p.why_not.empty()) {
      prelude = p.name;
      std::cout << fmt::format(
          "ramppi_fused_aot: the run-time compile's precompiled prelude {} {}\n", p.name,
          p.up_to_date ? "is up to date" : "built");
    } else {
      std::cout << "ramppi_fused_aot: no precompiled prelude for run-time compiles: " << p.why_not
                << "\n";
    }
  }
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("fused-", 0) == 0 && !wanted.count(n)) fs::remove(e.path());
    if (n.rfind("prelude-", 0) == 0 && n != prelude) fs::remove_all(e.path());
  }
  std::cout << fmt::format("ramppi_fused_aot: {} libraries compiled\n", compiled.load());
  return failed ? 1 : 0;
}
