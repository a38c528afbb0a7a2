#include "param_binding.hpp"

#include <fmt/format.h>

#include <cmath>
#include <algorithm>
#include <cstring>

#include "ramppi/config_reader.hpp"

namespace ramppi {

std::string range_text(const ParamRange& r) {
  if (r.has_lo && r.has_hi)
    return fmt::format("{}{}, {}{}", r.lo_open ? "(" : "[", r.lo, r.hi, r.hi_open ? ")" : "]");
  if (r.has_lo) return fmt::format("{} {}", r.lo_open ? ">" : ">=", r.lo);
  if (r.has_hi) return fmt::format("{} {}", r.hi_open ? "<" : "<=", r.hi);
  return "";
}

static bool in_range(const ParamRange& r, double v) {
  if (!std::isfinite(v)) return false;
  if (r.has_lo && (r.lo_open ? !(v > r.lo) : !(v >= r.lo))) return false;
  if (r.has_hi && (r.hi_open ? !(v < r.hi) : !(v <= r.hi))) return false;
  return true;
}

std::vector<std::string> split_choices(const char* choices) {
  std::vector<std::string> out;
  std::string cur;
  for (const char* c = choices; c && *c; ++c) {
    if (*c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += *c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::string param_value_text(const ParamSpec& s, const void* params) {
  const auto* base = static_cast<const unsigned char*>(params) + s.offset;
  switch (s.type) {
    case ParamType::Float: return fmt::format("{}", *reinterpret_cast<const float*>(base));
    case ParamType::Int: return fmt::format("{}", *reinterpret_cast<const int*>(base));
    case ParamType::Bool: return *reinterpret_cast<const bool*>(base) ? "true" : "false";
    case ParamType::Enum: {
      auto c = split_choices(s.choices);
      int i = *reinterpret_cast<const int*>(base);
      return i >= 0 && i < static_cast<int>(c.size()) ? fmt::format("\"{}\"", c[i]) : "?";
    }
    case ParamType::FloatList: {
      const int n = *reinterpret_cast<const int*>(static_cast<const unsigned char*>(params) +
                                                  s.count_offset);
      const float* f = reinterpret_cast<const float*>(base);
      std::string out = "[";
      for (int i = 0; i < n && i < 8; ++i) out += fmt::format("{}{}", i ? ", " : "", f[i]);
      if (n > 8) out += fmt::format(", ... ({} values)", n);
      return out + "]";
    }
  }
  return "?";
}

namespace detail {

void bind_params(PluginInstance& inst, const toml::table& table,
                 const std::vector<std::string>& skip_keys, const std::string& source,
                 const ValidateContext& ctx) {
  const PluginDescriptor& d = inst.descriptor();
  auto* base = static_cast<unsigned char*>(inst.params());
  // Parameters are reported as "<plugin>.<key>" so a message says whose key it is.
  TableReader r(table, source, d.name);
  r.allow(skip_keys);
  std::vector<std::string> names;
  for (int i = 0; i < d.n_params; ++i) {
    const ParamSpec& s = d.params[i];
    names.push_back(s.name);
    if (!r.has(s.name)) {
      r.allow({s.name});
      continue;
    }
    const std::string rule = range_text(s.range);
    switch (s.type) {
      case ParamType::Float: {
        double v = *r.get_float(s.name);
        r.require(in_range(s.range, v), s.name,
                  rule.empty() ? std::string("must be finite") : fmt::format("must be {}", rule));
        r.require(std::isfinite(static_cast<float>(v)) &&
                      in_range(s.range, static_cast<double>(static_cast<float>(v))),
                  s.name, fmt::format("is {} as a 32-bit float, outside {}", static_cast<float>(v),
                                      rule.empty() ? "the finite floats" : rule));
        *reinterpret_cast<float*>(base + s.offset) = static_cast<float>(v);
        break;
      }
      case ParamType::Int: {
        long long v = *r.get_int(s.name);
        r.require(in_range(s.range, static_cast<double>(v)) && v >= -2147483647LL &&
                      v <= 2147483647LL,
                  s.name, fmt::format("must be {}", rule.empty() ? "a 32-bit integer" : rule));
        *reinterpret_cast<int*>(base + s.offset) = static_cast<int>(v);
        break;
      }
      case ParamType::Bool:
        *reinterpret_cast<bool*>(base + s.offset) = *r.get_bool(s.name);
        break;
      case ParamType::Enum: {
        std::string v = *r.get_string(s.name);
        auto choices = split_choices(s.choices);
        auto it = std::find(choices.begin(), choices.end(), v);
        if (it == choices.end()) {
          std::string hint = closest(v, choices);
          r.fail(s.name, fmt::format("must be one of {}{}", s.choices,
                                     hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
        }
        *reinterpret_cast<int*>(base + s.offset) = static_cast<int>(it - choices.begin());
        break;
      }
      case ParamType::FloatList: {
        size_t row = 0;
        std::vector<double> v = *r.get_float_list(s.name, &row);
        if (row != 0 && s.row != 0 && row != s.row)
          r.fail(s.name, fmt::format("rows must have {} numbers, not {}", s.row, row));
        if (v.size() > s.capacity)
          r.fail(s.name, fmt::format("at most {} numbers fit, got {}", s.capacity, v.size()));
        if (s.row != 0 && v.size() % s.row != 0)
          r.fail(s.name, fmt::format("needs a multiple of {} numbers ([[...], ...] rows of {})",
                                     s.row, s.row));
        for (double x : v)
          r.require(in_range(s.range, x) && std::isfinite(static_cast<float>(x)), s.name,
                    rule.empty() ? std::string("every element must be finite")
                                 : fmt::format("every element must be {}", rule));
        float* f = reinterpret_cast<float*>(base + s.offset);
        for (size_t i = 0; i < v.size(); ++i) f[i] = static_cast<float>(v[i]);
        *reinterpret_cast<int*>(base + s.count_offset) = static_cast<int>(v.size());
        break;
      }
    }
  }
  try {
    r.finish();
  } catch (const ConfigError& e) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw ConfigError(fmt::format("{}; plugin '{}' takes: {}", e.what(), d.name,
                                  list.empty() ? "no parameters" : list));
  }
  const char* problem = nullptr;
  check_status(d.validate_params(inst.params(), &ctx, &problem), inst, "validate_params");
  if (problem) r.fail_here(fmt::format("plugin '{}': {}", d.name, problem));
}

}  // namespace ramppi::detail
}  // namespace ramppi
