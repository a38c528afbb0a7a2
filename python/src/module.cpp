// ramppi._core: the C++ side of the Python package (python/ramppi/__init__.py is the API).
//
// Configs load exactly as the CLI loads them (load_controller_config with the simulation's
// world extensions; overrides through config_with_overrides and override_error_message), with
// the plugin search path the package gives. Long calls release the GIL; C++ errors become the
// package's exception classes (ConfigError, PluginError, BackendError), set by _set_errors.
#include <fmt/format.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>

#include "py_plugins.hpp"
#include "py_values.hpp"
#include "ramppi/config.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/error.hpp"
#include "ramppi/input_files.hpp"
#include "ramppi/param_text.hpp"
#include "ramppi/plugin_host.hpp"
#include "ramppi/sim/simulator.hpp"
#include "ramppi/sim/world.hpp"
#include "ramppi/study/run_writer.hpp"
#include "ramppi/study/study.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace ramppi::python {

namespace {

// The package's exception classes; references never released (they outlive the interpreter's
// finalisation, when static destructors would run).
PyObject* g_config_error = nullptr;
PyObject* g_plugin_error = nullptr;
PyObject* g_backend_error = nullptr;

using Paths = std::vector<fs::path>;

ConfigExtensions extensions(const Paths& search_path) {
  ConfigExtensions e = world_config_extensions();
  e.plugin_search_path = search_path;
  return e;
}

// `config` with the overrides applied (a temp copy, or `out_file`), loaded as `ramppi run`
// loads it; errors about an override line name the override. `sim`: also [plant] and [run].
struct Loaded {
  fs::path path;  // the file loaded
  ControllerConfig controller;
  SimulationConfig simulation;
};
Loaded load_file(const fs::path& config, const std::vector<std::string>& sets, const Paths& search,
                 bool sim, const fs::path& out_file = {}) {
  Loaded l;
  l.path = config_with_overrides(config, sets, out_file);
  const bool temp = l.path != config && out_file.empty();
  try {
    l.controller = load_controller_config(l.path, extensions(search));
    if (sim) l.simulation = load_simulation_config(l.path, l.controller);
  } catch (const ConfigError& e) {
    const std::string m = override_error_message(e.what(), l.path, sets);
    // As the CLI: the copy stays where the message names it.
    if (temp && m.find(l.path.string()) == std::string::npos) fs::remove(l.path);
    throw ConfigError(m);
  }
  if (temp) fs::remove(l.path);
  return l;
}

py::array_t<float> owned(std::vector<float>&& v, const Shape& shape) {
  return float_array(std::move(v), shape);
}

// A plugin's parameters as Python values (every value of a list; py_values.hpp).
py::dict params_of(const PluginInstance& p) {
  py::dict d;
  if (!p.valid()) return d;
  const PluginDescriptor& desc = p.descriptor();
  for (int i = 0; i < desc.n_params; ++i)
    d[desc.params[i].name] = param_value(desc.params[i], p.params(), true);
  return d;
}

// A Python plugin's KeyboardInterrupt comes out as KeyboardInterrupt, not as the PluginError
// the host made of it. Runs `f` (which holds the GIL when it throws).
template <class F>
auto interruptible(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const PluginError& e) {
    if (!is_python_interrupt(e.what())) throw;
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
}

py::dict plugin_info(const PluginInstance& p) {
  py::dict d;
  d["name"] = p.name();
  d["kind"] = to_string(p.descriptor().kind);
  d["file"] = p.file().string();
  d["params"] = params_of(p);
  return d;
}

py::list cost_info(const std::vector<CostTerm>& terms) {
  py::list l;
  for (const CostTerm& t : terms) {
    py::dict d = plugin_info(t.plugin);
    d["weight"] = t.weight;
    l.append(d);
  }
  return l;
}

class PyController {
 public:
  PyController(ControllerConfig cc, std::string source) : source_(std::move(source)) {
    check_python_plugins_backend(cc);
    py::gil_scoped_release release;
    c_ = std::make_unique<Controller>(std::move(cc));
  }

  // The lock rule (docs/python.md, "Threads and the GIL"): every call that reads or writes
  // the controller's state holds mu_ throughout, the Python-side state (diag_, computed_,
  // last_x_) included. mu_ is waited for without the GIL, and the GIL is taken while mu_ is
  // held, never the other way round: a thread waiting for a busy controller never blocks the
  // Python plugins of the compute() it waits for. From inside a Python plugin the lock is only
  // tried: a busy controller (the plugin's own, which runs it) is a RuntimeError there, not a
  // deadlock.
  std::unique_lock<std::mutex> lock() {
    std::unique_lock<std::mutex> l(mu_, std::try_to_lock);
    if (l.owns_lock()) return l;
    if (in_python_plugin())
      throw std::runtime_error(
          "ramppi.Controller called from inside a Python plugin while that controller is busy "
          "(its compute() runs the plugin, or another call is running): a plugin must not call "
          "into the controller that runs it, nor wait for a busy one");
    py::gil_scoped_release release;
    l.lock();
    return l;
  }

  py::array_t<float> compute(py::handle h) {
    std::vector<float> x = read_state(h, "compute(x): x");
    auto l = lock();
    std::vector<float> u;
    interruptible([&] {
      py::gil_scoped_release release;
      u = c_->compute(x);
    });
    last_x_ = std::move(x);
    diag_ = py::none();
    computed_ = true;
    const py::ssize_t n = static_cast<py::ssize_t>(u.size());
    return owned(std::move(u), {n});
  }

  // The last compute()'s diagnostics; the arrays take over the controller's buffers (no copy).
  py::dict diagnostics() {
    auto l = lock();
    if (!computed_)
      throw std::logic_error("diagnostics(): no compute() since the start, reset() or restart()");
    if (!diag_.is_none()) return diag_;
    const auto& s = c_->config().settings;
    const py::ssize_t K = s.horizon, nu = c_->control_dim();
    py::dict d;
    // Controller::diagnostics() keeps them until the next compute(); this binding is the only
    // reader (under mu_), and keeps the arrays it made until then.
    Diagnostics* dg = const_cast<Diagnostics*>(&c_->diagnostics());
    const py::ssize_t Mc = static_cast<py::ssize_t>(dg->cost.size());
    d["S"] = owned(std::move(dg->cost), {Mc});
    d["rho"] = owned(std::move(dg->risk), {static_cast<py::ssize_t>(dg->risk.size())});
    d["S_tilde"] = owned(std::move(dg->total_cost),
                         {static_cast<py::ssize_t>(dg->total_cost.size())});
    d["weights"] = owned(std::move(dg->weights), {static_cast<py::ssize_t>(dg->weights.size())});
    d["mean_sequence"] = owned(std::move(dg->mean_sequence), {K, nu});
    const py::ssize_t Mu = static_cast<py::ssize_t>(dg->controls.size()) /
                           std::max<py::ssize_t>(1, K * nu);
    d["controls"] = owned(std::move(dg->controls), {Mu, K, nu});
    d["min_cost"] = dg->min_cost;
    d["penalised"] = dg->penalised;
    d["degenerate"] = dg->degenerate;
    d["iteration"] = c_->iteration() - 1;
    d["state"] = float_array(last_x_.data(), {static_cast<py::ssize_t>(last_x_.size())});
    diag_ = d;
    return d;
  }

  // Rollouts of the dynamics from the last state: each sequence of `controls` ([M][K][nu]).
  py::array_t<float> rollout(py::handle controls) {
    const int K = c_->config().settings.horizon, nu = c_->control_dim(), nx = c_->state_dim();
    Shape shape;
    const std::vector<float> U =
        float_values(controls,
                     Expect{"rollout(controls): controls",
                            {{-1, K, nu}},
                            fmt::format("(M, {}, {}) controls, M sequences of K controls", K, nu)},
                     &shape);
    auto l = lock();
    if (last_x_.empty()) throw std::logic_error("rollout(): no compute() yet");
    const int M = static_cast<int>(shape[0]);
    std::vector<float> traj(static_cast<size_t>(M) * (K + 1) * nx);
    interruptible([&] {
      py::gil_scoped_release release;
      const PluginInstance& dyn = c_->config().dynamics;
      const float dt = c_->config().settings.dt_s;
      std::vector<float> x(static_cast<size_t>(M) * nx), xn(x.size());
      for (int m = 0; m < M; ++m) std::copy(last_x_.begin(), last_x_.end(), x.begin() + m * nx);
      auto store = [&](int k) {
        for (int m = 0; m < M; ++m)
          std::copy(x.begin() + m * nx, x.begin() + (m + 1) * nx,
                    traj.begin() + (static_cast<size_t>(m) * (K + 1) + k) * nx);
      };
      store(0);
      for (int k = 0; k < K && M > 0; ++k) {
        check_status(dyn.descriptor().dynamics->step(dyn.params(), M, x.data(), U.data() + k * nu,
                                                     K * nu, dt, xn.data()),
                     dyn, "step");
        std::swap(x, xn);
        store(k + 1);
      }
    });
    return owned(std::move(traj), {M, K + 1, nx});
  }

  void reset() {
    auto l = lock();
    {
      py::gil_scoped_release release;
      c_->reset();
    }
    diag_ = py::none();
    computed_ = false;
  }

  void restart(py::handle V, unsigned iteration) {
    const py::ssize_t K = c_->config().settings.horizon, nu = c_->control_dim();
    const std::vector<float> v =
        float_values(V,
                     Expect{"restart(V): V",
                            {{K, nu}, {K * nu}},
                            fmt::format("the mean sequence, K x nu = {} x {} finite values", K, nu),
                            false,
                            true});
    auto l = lock();
    {
      py::gil_scoped_release release;
      c_->restart(v, iteration);
    }
    diag_ = py::none();
    computed_ = false;
  }

  py::array_t<float> mean_sequence() {
    auto l = lock();
    std::vector<float> v = c_->mean_sequence();
    return owned(std::move(v), {c_->config().settings.horizon, c_->control_dim()});
  }

  unsigned iteration() {
    auto l = lock();
    return c_->iteration();
  }

  // Times n calls of Controller::compute from C++ (the reference for the Python overhead).
  double bench_cpp(py::handle x, int n) {
    const std::vector<float> xs = read_state(x, "bench_cpp(x, n): x");
    auto l = lock();
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) (void)c_->compute(xs);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  py::dict settings() const {
    const ControllerConfig& c = c_->config();
    const ControllerSettings& s = c.settings;
    py::dict d;
    d["backend"] = s.backend == BackendKind::cuda ? "cuda" : "cpu";
    d["threads"] = s.threads;
    d["samples"] = s.samples;
    d["rollouts"] = s.rollouts;
    d["horizon"] = s.horizon;
    d["dt_s"] = s.dt_s;
    d["lambda"] = s.lambda;
    d["gamma"] = s.gamma;
    d["eta"] = s.eta;
    d["seed"] = s.seed;
    d["shift"] = s.shift;
    d["exploration"] = s.exploration == Exploration::integrated ? "integrated" : "white";
    d["control_cov"] = s.control_cov;
    d["u_min"] = s.u_min;
    d["u_max"] = s.u_max;
    d["u_init"] = s.u_init;
    d["risk_enabled"] = c.risk.enabled;
    return d;
  }

  py::dict plugins() const {
    const ControllerConfig& c = c_->config();
    py::dict d;
    d["dynamics"] = plugin_info(c.dynamics);
    d["cost"] = cost_info(c.running);
    d["terminal_cost"] = cost_info(c.terminal);
    d["risk_cost"] = cost_info(c.risk_costs);
    if (c.risk_metric.valid()) {
      py::dict r = plugin_info(c.risk_metric);
      r["bound"] = c.risk.bound;
      r["penalty"] = c.risk.penalty;
      r["variance_scale"] = c.risk.variance_scale;
      r["enabled"] = c.risk.enabled;
      d["risk"] = r;
    } else {
      d["risk"] = py::none();
    }
    if (c.disturbance.noise.valid()) {
      py::dict n = plugin_info(c.disturbance.noise);
      n["scale"] = c.disturbance.scale;
      d["disturbance"] = n;
    } else {
      d["disturbance"] = py::none();
    }
    return d;
  }

  Controller& controller() { return *c_; }
  const std::string& source() const { return source_; }
  std::mutex& mutex() { return mu_; }

 private:
  // The state x by py_values.hpp's rules: 1-D, floating point (the size and finiteness are
  // Controller::compute's checks).
  std::vector<float> read_state(py::handle h, const char* what) const {
    return float_values(h, Expect{what,
                                  {{-1}},
                                  fmt::format("a 1-D array of float32 or float64, the {} state "
                                              "values",
                                              c_->state_dim()),
                                  true});
  }

  std::unique_ptr<Controller> c_;
  std::string source_;
  std::mutex mu_;
  std::vector<float> last_x_;
  py::object diag_ = py::none();
  bool computed_ = false;
};

// The Python progress callback of a run, called about twice a second with the summary so far;
// also where Ctrl-C stops a run.
RunProgress progress_of(py::object cb, std::function<py::dict(const RunSummary&)> to_dict) {
  return [cb, to_dict](const RunSummary& s) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!cb.is_none()) cb(to_dict(s));
  };
}

py::dict summary_dict(const RunSummary& s) {
  py::dict d;
  d["laps"] = s.laps;
  d["invalid_laps"] = s.invalid_laps;
  d["sim_time_s"] = s.sim_time_s;
  d["iterations"] = s.iterations;
  d["obstacle_collisions"] = s.obstacle_collisions;
  d["boundary_violations"] = s.boundary_violations;
  d["collisions_per_lap"] = s.collisions_per_lap;
  d["lap_time_mean_s"] = s.lap_time_mean_s;
  d["iteration_ms_median"] = s.iteration_ms_median;
  d["failed"] = s.failed;
  d["failure"] = s.failure;
  return d;
}

// ramppi.run: the closed loop of `ramppi run`. Returns (summary.json text, log arrays or None).
py::tuple run(const fs::path& config, const std::vector<std::string>& sets, const Paths& search,
              const std::string& out, bool keep_log, std::optional<double> duration_s, int laps,
              py::object progress) {
  Loaded l = load_file(config, sets, search, true,
                       out.empty() || sets.empty() ? fs::path() : fs::path(out) / "config.toml");
  // None: not given; any value given, 0, -1 and nan too, is checked against run.duration_s's
  // range by the Simulator.
  if (duration_s) l.simulation.run.duration_s = static_cast<float>(*duration_s);
  if (laps >= 0) l.simulation.run.laps = laps;
  PyController pc(std::move(l.controller), config.string());
  Controller& c = pc.controller();
  const int nx = c.state_dim(), nu = c.control_dim();
  RunProgress prog = progress_of(progress, summary_dict);
  std::vector<float> t, x, u;
  std::vector<int> obst, off, lap;
  RunSummary s;
  const std::string name = sets.empty() || out.empty() ? config.string() : l.path.string();
  interruptible([&] {
    py::gil_scoped_release release;
    if (!out.empty()) {
      s = run_to_folder(c, l.simulation, name, out, true, prog);
    } else {
      Simulator sim(c, l.simulation);
      s = sim.run(
          [&](const StepRecord& r) {
            if (!keep_log) return;
            t.push_back(r.t);
            x.insert(x.end(), r.x.begin(), r.x.end());
            u.insert(u.end(), r.u.begin(), r.u.end());
            obst.push_back(r.in_obstacle);
            off.push_back(r.off_track);
            lap.push_back(r.lap);
          },
          prog);
    }
  });
  py::object log = py::none();
  if (out.empty() && keep_log) {
    const auto& dyn = *c.config().dynamics.descriptor().dynamics;
    py::dict d;
    const py::ssize_t n = static_cast<py::ssize_t>(t.size());
    d["t"] = owned(std::move(t), {n});
    d["x"] = owned(std::move(x), {n, nx});
    d["u"] = owned(std::move(u), {n, nu});
    d["in_obstacle"] = int_array(obst);
    d["off_track"] = int_array(off);
    d["lap"] = int_array(lap);
    d["state_names"] = std::string(dyn.state_names);
    d["control_names"] = std::string(dyn.control_names);
    log = d;
  }
  return py::make_tuple(summary_json(s, name), log);
}

}  // namespace

}  // namespace ramppi::python

PYBIND11_MODULE(_core, m) {
  using namespace ramppi;
  using namespace ramppi::python;
  m.doc() = "ramppi's C++ core (use the ramppi package)";
  m.attr("version") = RAMPPI_PY_VERSION;
  init_numpy_statics();  // before any thread can need them (py_values.hpp)

  m.def("_set_errors", [](py::object config, py::object plugin, py::object backend) {
    g_config_error = config.inc_ref().ptr();
    g_plugin_error = plugin.inc_ref().ptr();
    g_backend_error = backend.inc_ref().ptr();
  });
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      if (!g_config_error) throw;
      PyErr_SetObject(g_config_error, py::str(e.what()).ptr());
    } catch (const PluginError& e) {
      if (!g_plugin_error) throw;
      PyErr_SetObject(g_plugin_error, py::str(e.what()).ptr());
    } catch (const BackendError& e) {
      if (!g_backend_error) throw;
      PyErr_SetObject(g_backend_error, py::str(e.what()).ptr());
    }
  });

  m.def("default_plugin_search_path", [] { return default_plugin_search_path(); });
  m.def(
      "set_max_input_mib",
      [](py::handle mib) {
        // Any integer is passed on as it is (not clamped): the C++ check names the value given.
        const long long v = integer_in(mib, "set_max_input_mib(mib): mib",
                                       std::numeric_limits<long long>::min(),
                                       std::numeric_limits<long long>::max());
        try {
          set_max_input_mib(v);
        } catch (const ConfigError& e) {  // "= -5: ..." from the C++ check, named here
          throw ConfigError(fmt::format("set_max_input_mib({}): mib {}", v, e.what()));
        }
      },
      py::arg("mib"),
      "The size cap (MiB, default 16) of the config, track and study files this process reads; "
      "ConfigError outside [1, 1048576].");
  m.def(
      "max_input_mib", [] { return max_input_mib(); }, "The size cap (MiB) of input files.");

  py::class_<PyController>(m, "_Controller")
      .def("compute", &PyController::compute, py::arg("x"))
      .def("diagnostics", &PyController::diagnostics)
      .def("rollout", &PyController::rollout, py::arg("controls"))
      .def("reset", &PyController::reset)
      .def("restart", &PyController::restart, py::arg("mean_sequence"), py::arg("iteration"))
      .def("mean_sequence", &PyController::mean_sequence)
      .def("bench_cpp", &PyController::bench_cpp)
      .def("settings", &PyController::settings)
      .def("plugins", &PyController::plugins)
      .def_property_readonly("source", &PyController::source)
      .def_property_readonly("state_size",
                             [](PyController& c) { return c.controller().state_dim(); })
      .def_property_readonly("control_size",
                             [](PyController& c) { return c.controller().control_dim(); })
      .def_property_readonly("iteration", &PyController::iteration)
      .def_property_readonly("backend",
                             [](PyController& c) { return c.controller().backend().name(); })
      .def_property_readonly("backend_info",
                             [](PyController& c) { return c.controller().backend().info(); })
      .def_property_readonly(
          "state_names",
          [](PyController& c) {
            return std::string(c.controller().config().dynamics.descriptor().dynamics->state_names);
          })
      .def_property_readonly(
          "control_names",
          [](PyController& c) {
            return std::string(
                c.controller().config().dynamics.descriptor().dynamics->control_names);
          })
      .def("world_json", [](PyController& c) { return world_json(*c.controller().config().world); })
      .def_property_readonly("python_plugins", [](PyController& c) {
        return python_plugins_of(c.controller().config());
      });

  m.def(
      "_controller_from_file",
      [](const fs::path& file, const std::vector<std::string>& sets, const Paths& search) {
        Loaded l;
        {
          py::gil_scoped_release release;
          l = load_file(file, sets, search, false);
        }
        return std::make_unique<PyController>(std::move(l.controller), file.string());
      },
      py::arg("file"), py::arg("sets"), py::arg("search_path"));
  m.def(
      "_controller_from_toml",
      [](const std::string& text, const std::string& source, const fs::path& base_dir,
         const Paths& search) {
        ControllerConfig cc;
        {
          py::gil_scoped_release release;
          cc = parse_controller_config(text, source, base_dir, extensions(search));
        }
        return std::make_unique<PyController>(std::move(cc), source);
      },
      py::arg("text"), py::arg("source"), py::arg("base_dir"), py::arg("search_path"));
  m.def(
      "_validate",
      [](const fs::path& file, const std::vector<std::string>& sets, const Paths& search) {
        py::gil_scoped_release release;
        Loaded l = load_file(file, sets, search, true);
        check_python_plugins_backend(l.controller);
      },
      py::arg("file"), py::arg("sets"), py::arg("search_path"));
  m.def("_run", &run, py::arg("config"), py::arg("sets"), py::arg("search_path"), py::arg("out"),
        py::arg("keep_log"), py::arg("duration_s"), py::arg("laps"), py::arg("progress"));
  m.def(
      "_study",
      [](const fs::path& file, const fs::path& out, int workers, int laps,
         const std::vector<std::string>& sets, const std::vector<long long>& seeds, bool dry_run,
         bool quiet) {
        StudyOptions o;
        o.file = file;
        o.out = out;
        o.workers = workers;
        o.laps = laps;
        o.sets = sets;
        o.seeds = seeds;
        o.dry_run = dry_run;
        o.quiet = quiet;
        py::gil_scoped_release release;
        const int bad = run_study(o);
        std::fflush(stdout);
        return bad;
      },
      py::arg("file"), py::arg("out"), py::arg("workers"), py::arg("laps"), py::arg("sets"),
      py::arg("seeds"), py::arg("dry_run"), py::arg("quiet"));
  m.def("_study_table", [](const fs::path& dir) { return study_table(dir); });

  bind_python_plugins(m);
}
