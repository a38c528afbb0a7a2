// The contract every plugin keeps, checked over every plugin file in the build's plugin
// folder (RAMPPI_BINARY_DIR/plugins): a plugin dropped there is tested without editing this
// file. Only what the SDK lets one assert of any plugin of a kind is checked; where a
// property holds for all plugins but a few, the few are listed below (kExceptions), each
// with its reason, and a listed name that is not found fails the test.
//
//   every plugin  descriptor: magic, ABI, kind and ops, name = file name, doc, version,
//                 device source; parameter specs: names, offsets and sizes inside Params,
//                 unit and doc, ranges, defaults inside their ranges, defaults validate
//   dynamics      dims in [1, kMax*Dim] and one name per component; on states and controls
//                 in [-1, 1] (and 0): steps are finite, deterministic, and the batch entry
//                 points agree with one step at a time (the default disturbed step is
//                 F(x, u) + g .* w)
//   cost          finite and deterministic on finite inputs (with a track and obstacles, and
//                 without a world), batch = one at a time, terminal calls (u = nullptr)
//   noise         finite, the same bits for the same key (a fresh instance too), other bits
//                 for another key (rollout, step, iteration, sample, seed, purpose), rollout0
//                 offsets the batch, and the defaults zero-mean and sign-symmetric (the SDK
//                 declares no mean or std per plugin, so these are the moments one can
//                 assert of every plugin: noise_plugin.hpp asks for them)
//   risk          finite, deterministic, order-free (the Samples interface only offers
//                 symmetric functions), 0 for N = 0, monotone in a shift of all values, and
//                 rho(c, ..., c) = c
//
// Statistical checks use 5 standard errors on fixed Philox streams (deterministic).
#include <doctest/doctest.h>

#include <ramppi/error.hpp>
#include <ramppi/plugin_host.hpp>
#include <ramppi/sdk/philox.hpp>
#include <ramppi/sdk/world.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using ramppi::PluginKind;

const fs::path kPluginDir = RAMPPI_BINARY_DIR "/plugins";

// Properties that hold for every plugin of a kind but the ones listed, and why.
struct Exception {
  const char* plugin;
  const char* why;
};
// Noise: a different key gives different draws. Not for a plugin that draws nothing.
const Exception kNoiseDeterministic[] = {
    {"none", "w = 0 always and no random numbers are drawn (its draws are checked to be 0)"},
};
// Risk: rho(c, ..., c) = c (translation-equivariant metrics). Not for a probability.
const Exception kRiskNotConstantPreserving[] = {
    {"chance", "rho is the fraction of unsafe rollouts, in [0, 1], not a cost level"},
};

template <size_t N>
bool listed(const Exception (&list)[N], const std::string& name) {
  for (const Exception& e : list)
    if (name == e.plugin) return true;
  return false;
}

ramppi::PluginHost& host() {
  static ramppi::PluginHost h({kPluginDir});
  return h;
}

bool is_shared_library(const fs::path& p) {
  const std::string e = p.extension().string();
  return e == ".so" || e == ".dylib" || e == ".dll";
}

struct Catalogue {
  std::vector<const ramppi::LoadedPlugin*> plugins;
  std::vector<std::string> failures;  // "file: message"
};

// Every plugin file in the folder, loaded once.
const Catalogue& catalogue() {
  static const Catalogue c = [] {
    Catalogue c;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(kPluginDir))
      if (e.is_regular_file() && is_shared_library(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      try {
        c.plugins.push_back(&host().load_file(f));
      } catch (const std::exception& ex) {
        c.failures.push_back(f.filename().string() + ": " + ex.what());
      }
    }
    return c;
  }();
  return c;
}

std::vector<const ramppi::LoadedPlugin*> of_kind(PluginKind k) {
  std::vector<const ramppi::LoadedPlugin*> v;
  for (const auto* p : catalogue().plugins)
    if (p->descriptor->kind == k) v.push_back(p);
  return v;
}

std::set<std::string> names_of(PluginKind k) {
  std::set<std::string> s;
  for (const auto* p : of_kind(k)) s.insert(p->descriptor->name);
  return s;
}

// The (state_dim, control_dim) of every dynamics plugin in the folder: the sizes the other
// kinds must accept.
std::vector<ramppi::ValidateContext> dynamics_sizes() {
  std::vector<ramppi::ValidateContext> v;
  for (const auto* p : of_kind(PluginKind::Dynamics))
    v.push_back({p->descriptor->dynamics->state_dim, p->descriptor->dynamics->control_dim});
  return v;
}

// nullptr when the defaults are admissible for ctx, else the validator's message.
const char* validate_defaults(const ramppi::PluginInstance& inst, ramppi::ValidateContext ctx) {
  const char* problem = nullptr;
  const ramppi::PluginStatus status = inst.descriptor().validate_params(inst.params(), &ctx,
                                                                        &problem);
  return status ? status : problem;
}

std::vector<std::string> split_names(const std::string& s) {
  std::vector<std::string> out;
  size_t a = 0;
  while (true) {
    const size_t b = s.find(',', a);
    out.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

bool snake_case(const std::string& s) {
  if (s.empty() || !(s[0] >= 'a' && s[0] <= 'z')) return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

bool in_range(double v, const ramppi::ParamRange& r) {
  if (!std::isfinite(v)) return false;
  if (r.has_lo && (r.lo_open ? !(v > r.lo) : !(v >= r.lo))) return false;
  if (r.has_hi && (r.hi_open ? !(v < r.hi) : !(v <= r.hi))) return false;
  return true;
}

template <class T>
T read_field(const ramppi::PluginInstance& inst, size_t offset) {
  T v;
  std::memcpy(&v, static_cast<const unsigned char*>(inst.params()) + offset, sizeof(T));
  return v;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

bool all_finite(const std::vector<float>& v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

std::vector<float> uniform_values(std::mt19937_64& g, size_t n, float lo, float hi) {
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = d(g);
  return v;
}

}  // namespace

// ---- every plugin ------------------------------------------------------------------------------

TEST_CASE("contract: every file in the plugin folder is a loadable plugin named after its file") {
  const Catalogue& c = catalogue();
  for (const std::string& f : c.failures) FAIL_CHECK("plugin file failed to load: " << f);
  std::set<std::string> names;
  for (const auto* p : c.plugins) {
    const std::string name = p->descriptor->name;
    CAPTURE(name);
    CHECK(p->file.stem().string() == "ramppi_" + name);  // the host finds it by this name
    CHECK(names.insert(name).second);
  }
  for (PluginKind k :
       {PluginKind::Dynamics, PluginKind::Cost, PluginKind::Noise, PluginKind::Risk}) {
    CAPTURE(ramppi::to_string(k));
    CHECK(!of_kind(k).empty());
  }
  for (const Exception& e : kNoiseDeterministic)
    CHECK_MESSAGE(names_of(PluginKind::Noise).count(e.plugin), e.plugin);
  for (const Exception& e : kRiskNotConstantPreserving)
    CHECK_MESSAGE(names_of(PluginKind::Risk).count(e.plugin), e.plugin);
}

TEST_CASE("contract: descriptors and parameter specs of every plugin") {
  const auto sizes = dynamics_sizes();
  for (const auto* lp : catalogue().plugins) {
    const ramppi::PluginDescriptor& d = *lp->descriptor;
    const std::string name = d.name ? d.name : "";
    CAPTURE(name);
    CHECK(d.magic == ramppi::kPluginMagic);
    CHECK(d.abi_version == ramppi::kPluginAbiVersion);
    CHECK(snake_case(name));
    REQUIRE(d.doc != nullptr);
    CHECK(std::string(d.doc).size() > 40);
    REQUIRE(d.version != nullptr);
    CHECK(std::string(d.version).size() > 0);
    // exactly the ops of its kind
    CHECK((d.dynamics != nullptr) == (d.kind == PluginKind::Dynamics));
    CHECK((d.cost != nullptr) == (d.kind == PluginKind::Cost));
    CHECK((d.noise != nullptr) == (d.kind == PluginKind::Noise));
    CHECK((d.risk != nullptr) == (d.kind == PluginKind::Risk));
    // the device code the CUDA backend compiles: the math struct's source and its name
    REQUIRE(d.device_source != nullptr);
    REQUIRE(d.device_type != nullptr);
    CHECK(std::string(d.device_source).find("struct " + std::string(d.device_type)) !=
          std::string::npos);
    // Params: plain data the host stores 16-byte aligned
    CHECK(d.params_size >= 1);
    CHECK(d.params_align >= 1);
    CHECK(d.params_align <= 16);
    CHECK((d.params_align & (d.params_align - 1)) == 0);
    CHECK(d.params_size % d.params_align == 0);
    CHECK(d.n_params >= 0);
    CHECK((d.n_params == 0 || d.params != nullptr));
    CHECK((d.init_params != nullptr));
    CHECK((d.validate_params != nullptr));

    const ramppi::PluginInstance inst(*lp);  // the defaults
    std::set<std::string> keys;
    for (int i = 0; i < d.n_params; ++i) {
      const ramppi::ParamSpec& s = d.params[i];
      const std::string key = s.name ? s.name : "";
      CAPTURE(key);
      CHECK(snake_case(key));
      CHECK(keys.insert(key).second);
      REQUIRE(s.unit != nullptr);
      REQUIRE(s.doc != nullptr);
      CHECK(std::string(s.doc).size() > 0);
      // bool and enum values have no unit; numbers have one ("1" if dimensionless)
      if (s.type != ramppi::ParamType::Bool && s.type != ramppi::ParamType::Enum)
        CHECK(std::string(s.unit).size() > 0);
      const ramppi::ParamRange& r = s.range;
      if (r.has_lo && r.has_hi) CHECK((r.lo_open || r.hi_open ? r.lo < r.hi : r.lo <= r.hi));
      switch (s.type) {
        case ramppi::ParamType::Float: {
          REQUIRE(s.offset % alignof(float) == 0);
          REQUIRE(s.offset + sizeof(float) <= d.params_size);
          const float v = read_field<float>(inst, s.offset);
          CAPTURE(v);
          CHECK(in_range(v, r));
          break;
        }
        case ramppi::ParamType::Int: {
          REQUIRE(s.offset % alignof(int) == 0);
          REQUIRE(s.offset + sizeof(int) <= d.params_size);
          const int v = read_field<int>(inst, s.offset);
          CAPTURE(v);
          CHECK(in_range(v, r));
          break;
        }
        case ramppi::ParamType::Bool: {
          REQUIRE(s.offset + sizeof(bool) <= d.params_size);
          const unsigned char v = read_field<unsigned char>(inst, s.offset);
          CHECK(v <= 1);
          break;
        }
        case ramppi::ParamType::Enum: {
          REQUIRE(s.offset % alignof(int) == 0);
          REQUIRE(s.offset + sizeof(int) <= d.params_size);
          REQUIRE(s.choices != nullptr);
          const std::vector<std::string> choices = split_names(s.choices);
          for (const std::string& ch : choices) CHECK(snake_case(ch));
          const int v = read_field<int>(inst, s.offset);
          CAPTURE(v);
          CHECK(v >= 0);
          CHECK(v < static_cast<int>(choices.size()));
          break;
        }
        case ramppi::ParamType::FloatList: {
          REQUIRE(s.offset % alignof(float) == 0);
          REQUIRE(s.capacity >= 1);
          REQUIRE(s.offset + s.capacity * sizeof(float) <= d.params_size);
          REQUIRE(s.count_offset % alignof(int) == 0);
          REQUIRE(s.count_offset + sizeof(int) <= d.params_size);
          // the count is not inside the array
          CHECK((s.count_offset + sizeof(int) <= s.offset ||
                 s.count_offset >= s.offset + s.capacity * sizeof(float)));
          if (s.row > 0) CHECK(s.capacity % s.row == 0);
          const int n = read_field<int>(inst, s.count_offset);
          CAPTURE(n);
          REQUIRE(n >= 0);
          REQUIRE(n <= static_cast<int>(s.capacity));
          for (int k = 0; k < n; ++k) {
            CAPTURE(k);
            CHECK(in_range(read_field<float>(inst, s.offset + k * sizeof(float)), r));
          }
          break;
        }
        default: FAIL_CHECK("unknown parameter type " << static_cast<int>(s.type));
      }
    }
    // The defaults validate with unknown sizes (state_dim = 0: a [dynamics] table on its own,
    // PluginInstance without a context) ...
    const char* msg = validate_defaults(inst, {0, 0});
    CHECK_MESSAGE(msg == nullptr, (msg ? msg : ""));
    // ... and the dynamics' own defaults with their sizes; noise for every dynamics' size
    // and the largest; costs for at least one dynamics' size (a cost may need components a
    // small model lacks, e.g. speed's v_index = 3 with the 3-state unicycle).
    if (d.kind == PluginKind::Dynamics) {
      msg = validate_defaults(inst, {d.dynamics->state_dim, d.dynamics->control_dim});
      CHECK_MESSAGE(msg == nullptr, (msg ? msg : ""));
    }
    if (d.kind == PluginKind::Noise) {
      auto all = sizes;
      all.push_back({1, 1});
      all.push_back({ramppi::kMaxStateDim, ramppi::kMaxControlDim});
      for (const auto& ctx : all) {
        CAPTURE(ctx.state_dim);
        msg = validate_defaults(inst, ctx);
        CHECK_MESSAGE(msg == nullptr, (msg ? msg : ""));
      }
    }
    if (d.kind == PluginKind::Cost) {
      int ok = 0;
      for (const auto& ctx : sizes) ok += validate_defaults(inst, ctx) == nullptr;
      CHECK(ok > 0);
    }
    // Keys the framework reads from the plugin's table before the plugin sees it.
    std::vector<std::string> reserved = {"plugin"};
    if (d.kind == PluginKind::Cost) reserved.push_back("weight");
    if (d.kind == PluginKind::Noise) reserved.push_back("scale");
    if (d.kind == PluginKind::Risk)
      reserved.insert(reserved.end(), {"bound", "penalty", "variance_scale"});
    for (const std::string& k : reserved) CHECK_MESSAGE(keys.count(k) == 0, "reserved key " << k);
  }
}

// ---- dynamics ----------------------------------------------------------------------------------

TEST_CASE(
    "contract: every dynamics plugin steps finitely and deterministically; batch = one step") {
  std::mt19937_64 g(21);
  for (const auto* lp : of_kind(PluginKind::Dynamics)) {
    const ramppi::PluginDescriptor& d = *lp->descriptor;
    const ramppi::DynamicsOps& ops = *d.dynamics;
    CAPTURE(std::string(d.name));
    const int nx = ops.state_dim, nu = ops.control_dim;
    REQUIRE(nx >= 1);
    REQUIRE(nx <= ramppi::kMaxStateDim);
    REQUIRE(nu >= 1);
    REQUIRE(nu <= ramppi::kMaxControlDim);
    REQUIRE(ops.state_names != nullptr);
    REQUIRE(ops.control_names != nullptr);
    const auto sn = split_names(ops.state_names), cn = split_names(ops.control_names);
    CHECK(static_cast<int>(sn.size()) == nx);
    CHECK(static_cast<int>(cn.size()) == nu);
    for (const auto& s : sn) CHECK(!s.empty());
    for (const auto& s : cn) CHECK(!s.empty());
    CHECK((ops.step != nullptr));
    CHECK((ops.disturbed_step != nullptr));

    const ramppi::PluginInstance inst(*lp);
    const int count = 33;  // row 0: x = 0, u = 0; then states and controls in [-1, 1]
    std::vector<float> x = uniform_values(g, count * nx, -1.f, 1.f);
    std::vector<float> u = uniform_values(g, count * nu, -1.f, 1.f);
    std::fill(x.begin(), x.begin() + nx, 0.f);
    std::fill(u.begin(), u.begin() + nu, 0.f);
    const std::vector<float> w = uniform_values(g, count * nx, -1.f, 1.f);
    const std::vector<float> scale = uniform_values(g, nx, 0.f, 0.1f);
    for (float dt : {0.02f, 0.1f}) {
      CAPTURE(dt);
      std::vector<float> one(count * nx), again(count * nx);
      for (int i = 0; i < count; ++i) {
        inst.step(&x[i * nx], &u[i * nu], dt, &one[i * nx]);
        inst.step(&x[i * nx], &u[i * nu], dt, &again[i * nx]);
      }
      CHECK(all_finite(one));
      CHECK(same_bits(one, again));
      std::vector<float> batch(count * nx, NAN);
      ops.step(inst.params(), count, x.data(), u.data(), nu, dt, batch.data());
      CHECK(same_bits(batch, one));
      // u_stride 0: one control for every state
      std::vector<float> shared(count * nx), ref(count * nx);
      ops.step(inst.params(), count, x.data(), &u[nu], 0, dt, shared.data());
      for (int i = 0; i < count; ++i) inst.step(&x[i * nx], &u[nu], dt, &ref[i * nx]);
      CHECK(same_bits(shared, ref));
      // disturbed step: finite, deterministic; by default F(x, u) + g .* w
      std::vector<float> dist(count * nx), dist2(count * nx);
      ops.disturbed_step(inst.params(), count, x.data(), u.data(), nu, w.data(), scale.data(), dt,
                         dist.data());
      ops.disturbed_step(inst.params(), count, x.data(), u.data(), nu, w.data(), scale.data(), dt,
                         dist2.data());
      CHECK(all_finite(dist));
      CHECK(same_bits(dist, dist2));
      if (!ops.has_custom_disturbed_step)
        for (int i = 0; i < count * nx; ++i) {
          const float expect = one[i] + scale[i % nx] * w[i];
          REQUIRE(std::abs(dist[i] - expect) <= 1e-6f * (1.f + std::abs(expect)));
        }
    }
  }
}

// ---- costs -------------------------------------------------------------------------------------

namespace {
// A straight track along +x (e = y, s = x mod 1.5, half-width 0.3) on a 0.02 m grid over
// x in [0, 2], y in [-0.4, 0.4], and two obstacles on it.
struct ContractWorld {
  static constexpr int kNx = 100, kNy = 40;
  std::vector<float> grid = std::vector<float>(3 * kNx * kNy);
  std::vector<float> obstacles = {0.5f, 0.f, 0.1f, 1.2f, 0.2f, 0.15f};
  ContractWorld() {
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) {
        float* c = &grid[3 * (j * kNx + i)];
        const double x = (i + 0.5) * 0.02, y = -0.4 + (j + 0.5) * 0.02;
        c[0] = static_cast<float>(y);
        c[1] = static_cast<float>(std::fmod(x, 1.5));
        c[2] = 0.3f;
      }
  }
  ramppi::CostContext context(bool with_world, int nx, const float* x0) const {
    ramppi::CostContext ctx{};
    if (with_world) {
      ctx.world.track = {grid.data(), kNx, kNy, 0.f, -0.4f, 0.02f, 1.5f};
      ctx.world.obstacles = obstacles.data();
      ctx.world.n_obstacles = static_cast<int>(obstacles.size() / 3);
    } else {
      ctx.world.track = {nullptr, 0, 0, 0.f, 0.f, 0.f, 0.f};
      ctx.world.obstacles = nullptr;
      ctx.world.n_obstacles = 0;
    }
    for (int i = 0; i < nx; ++i) ctx.x0[i] = x0[i];
    ctx.state_dim = nx;
    ctx.dt = 0.02f;
    return ctx;
  }
};
}  // namespace

TEST_CASE("contract: every cost plugin is finite and deterministic on finite inputs") {
  const ContractWorld world;
  std::mt19937_64 g(22);
  for (const auto* lp : of_kind(PluginKind::Cost)) {
    const ramppi::PluginDescriptor& d = *lp->descriptor;
    CAPTURE(std::string(d.name));
    const ramppi::PluginInstance inst(*lp);
    for (const ramppi::ValidateContext& size : dynamics_sizes()) {
      if (validate_defaults(inst, size) != nullptr) continue;  // needs a larger state
      const int nx = size.state_dim, nu = size.control_dim;
      CAPTURE(nx);
      const int count = 64;
      // positions over the track (and off it), other components in [-1, 1]
      std::vector<float> x = uniform_values(g, count * nx, -1.f, 1.f);
      for (int i = 0; i < count; ++i) {
        x[i * nx] = std::uniform_real_distribution<float>(-0.2f, 2.2f)(g);
        if (nx > 1) x[i * nx + 1] = std::uniform_real_distribution<float>(-0.5f, 0.5f)(g);
      }
      const std::vector<float> u = uniform_values(g, count * nu, -1.f, 1.f);
      for (bool with_world : {true, false}) {
        CAPTURE(with_world);
        const ramppi::CostContext ctx = world.context(with_world, nx, &x[0]);
        for (int k : {0, 5}) {
          for (bool terminal : {false, true}) {
            CAPTURE(terminal);
            const float* uu = terminal ? nullptr : u.data();
            std::vector<float> one(count, 0.f), again(count, 0.f), batch(count, 0.f);
            for (int i = 0; i < count; ++i) {
              d.cost->accumulate(inst.params(), &ctx, 1, &x[i * nx], uu ? uu + i * nu : nullptr, 0,
                                 k, 1.f, &one[i]);
              d.cost->accumulate(inst.params(), &ctx, 1, &x[i * nx], uu ? uu + i * nu : nullptr, 0,
                                 k, 1.f, &again[i]);
            }
            CHECK(all_finite(one));
            CHECK(same_bits(one, again));
            d.cost->accumulate(inst.params(), &ctx, count, x.data(), uu, nu, k, 1.f, batch.data());
            CHECK(same_bits(batch, one));
            // out[i] += weight * cost
            std::vector<float> weighted(count, 1.f);
            d.cost->accumulate(inst.params(), &ctx, count, x.data(), uu, nu, k, -2.f,
                               weighted.data());
            for (int i = 0; i < count; ++i)
              REQUIRE(weighted[i] == doctest::Approx(1.f - 2.f * one[i]).epsilon(1e-6));
          }
        }
      }
    }
  }
}

// ---- noise -------------------------------------------------------------------------------------

namespace {
std::vector<float> noise_draws(const ramppi::PluginInstance& p, int dim, int count,
                               unsigned long long seed, unsigned iteration, unsigned sample,
                               unsigned rollout0, unsigned step,
                               unsigned purpose = ramppi::kRngDisturbance) {
  std::vector<float> w(static_cast<size_t>(count) * dim);
  p.sample_noise(dim, count, seed, purpose, iteration, sample, rollout0, step, w.data());
  return w;
}
}  // namespace

TEST_CASE("contract: every noise plugin draws deterministically from its key, finite") {
  std::set<int> dims = {1, ramppi::kMaxStateDim};
  for (const auto& s : dynamics_sizes()) dims.insert(s.state_dim);
  const int count = 2000;  // enough that even a 2% impulse jumps (P(no jump) = 0.98^2000)
  for (const auto* lp : of_kind(PluginKind::Noise)) {
    const std::string name = lp->descriptor->name;
    CAPTURE(name);
    for (int dim : dims) {
      CAPTURE(dim);
      const auto inst = host().instantiate(name, PluginKind::Noise, "", {dim, 1});
      const auto a = noise_draws(inst, dim, count, 3, 1, 2, 0, 4);
      REQUIRE(all_finite(a));
      // bit for bit: the same instance, a fresh instance
      CHECK(same_bits(a, noise_draws(inst, dim, count, 3, 1, 2, 0, 4)));
      CHECK(same_bits(a, noise_draws(host().instantiate(name, PluginKind::Noise, "", {dim, 1}), dim,
                                     count, 3, 1, 2, 0, 4)));
      // draw i uses rollout0 + i: a batch starting at rollout 10 is a's rows 10..
      CHECK(same_bits(noise_draws(inst, dim, count - 10, 3, 1, 2, 10, 4),
                      std::vector<float>(a.begin() + 10 * dim, a.end())));
      if (listed(kNoiseDeterministic, name)) {
        for (float x : a) CHECK(x == 0.f);
        continue;
      }
      // another rollout, step, iteration, sample, seed or purpose: other draws
      int differing_rows = 0;
      for (int k = 1; k < count; ++k)
        differing_rows += std::memcmp(&a[k * dim], &a[(k - 1) * dim], dim * sizeof(float)) != 0;
      CHECK(differing_rows > 0);
      CHECK_FALSE(same_bits(a, noise_draws(inst, dim, count, 3, 1, 2, 0, 5)));
      CHECK_FALSE(same_bits(a, noise_draws(inst, dim, count, 3, 2, 2, 0, 4)));
      CHECK_FALSE(same_bits(a, noise_draws(inst, dim, count, 3, 1, 3, 0, 4)));
      CHECK_FALSE(same_bits(a, noise_draws(inst, dim, count, 4, 1, 2, 0, 4)));
      CHECK_FALSE(same_bits(a, noise_draws(inst, dim, count, 3, 1, 2, 0, 4, ramppi::kRngPlant)));
    }
  }
}

TEST_CASE("contract: every noise plugin's defaults are zero-mean and sign-symmetric") {
  // Per component: |mean| <= 5 SE with SE = sample std / sqrt(n); among the non-zero draws,
  // #positive - #negative within 5 binomial SE (sqrt(#non-zero), p = 1/2).
  const int dim = 4, n = 100000;
  for (const auto* lp : of_kind(PluginKind::Noise)) {
    const std::string name = lp->descriptor->name;
    CAPTURE(name);
    const auto inst = host().instantiate(name, PluginKind::Noise, "", {dim, 1});
    const auto w = noise_draws(inst, dim, n, 17, 0, 0, 0, 0);
    for (int i = 0; i < dim; ++i) {
      CAPTURE(i);
      double s = 0, s2 = 0;
      long pos = 0, neg = 0;
      for (int k = 0; k < n; ++k) {
        const double x = w[k * dim + i];
        s += x;
        pos += x > 0;
        neg += x < 0;
      }
      const double mean = s / n;
      for (int k = 0; k < n; ++k) s2 += (w[k * dim + i] - mean) * (w[k * dim + i] - mean);
      const double sd = std::sqrt(s2 / n);
      CAPTURE(mean);
      CAPTURE(sd);
      CHECK(std::abs(mean) <= 5.0 * sd / std::sqrt(n));
      CHECK(std::abs(static_cast<double>(pos - neg)) <=
            5.0 * std::sqrt(static_cast<double>(pos + neg)));
    }
  }
}

// ---- risk --------------------------------------------------------------------------------------

TEST_CASE(
    "contract: every risk plugin is finite, deterministic, order-free and monotone in a shift") {
  std::mt19937_64 g(23);
  std::normal_distribution<float> normal(0.5f, 1.f);
  for (const auto* lp : of_kind(PluginKind::Risk)) {
    const std::string name = lp->descriptor->name;
    CAPTURE(name);
    const ramppi::PluginInstance inst(*lp);
    auto rho = [&](const std::vector<float>& v) {
      return inst.risk(v.data(), v.data(), static_cast<int>(v.size()));  // peaks = values
    };
    CHECK(rho({}) == 0.f);  // N = 0 (PluginInstance::risk allows it)
    for (int trial = 0; trial < 12; ++trial) {
      const int n = trial == 0 ? 1 : (trial == 1 ? 2 : 1 + static_cast<int>(g() % 400));
      CAPTURE(n);
      std::vector<float> v(n);
      for (auto& x : v) x = normal(g);
      const float r = rho(v);
      const float tol = 1e-5f * (1.f + std::abs(r));
      REQUIRE(std::isfinite(r));
      CHECK(rho(v) == r);
      std::vector<float> shuffled = v;
      std::shuffle(shuffled.begin(), shuffled.end(), g);
      CHECK(std::abs(rho(shuffled) - r) <= tol);
      for (float c : {0.01f, 0.5f, 3.f, 40.f}) {
        CAPTURE(c);
        std::vector<float> up = v;
        for (auto& x : up) x += c;
        CHECK(rho(up) >= r - tol);
      }
      if (!listed(kRiskNotConstantPreserving, name))
        for (float c : {-2.5f, 0.f, 0.75f, 30.f}) {
          CAPTURE(c);
          CHECK(rho(std::vector<float>(n, c)) == doctest::Approx(c).epsilon(1e-6).scale(1.0));
        }
    }
  }
}
